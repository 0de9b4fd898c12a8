"""The plugins (morphdev.plugins): entry points, unknown names, failing plugins, the listing command."""
import subprocess
import sys

import pytest

from morphdev.config import ConfigError
from morphdev.plugins import Registry, UnknownNameError, get_registry


def test_builtins_come_from_entry_points_of_the_morphdev_distribution():
    reg = get_registry()
    assert "legged" in reg.names("morphology")
    assert {"none", "linear"} <= set(reg.names("growth"))
    assert all(e.distribution == "morphdev" for e in reg.entries())


def test_unknown_name_lists_the_known_ones():
    with pytest.raises(UnknownNameError, match=r"growth.name=spiral: unknown growth; known: .*linear.*none"):
        get_registry().config("growth", "spiral", {}, "growth")


def test_unknown_key_and_wrong_type_are_one_line_errors():
    with pytest.raises(ConfigError, match=r"growth.*wobble"):
        get_registry().config("growth", "linear", {"wobble": 1}, "growth")
    with pytest.raises(ConfigError, match=r"growth.until"):
        get_registry().config("growth", "linear", {"until": "soon"}, "growth")


def test_unknown_kind_is_refused():
    with pytest.raises(ValueError, match="unknown kind"):
        Registry().add("robot", "x", object)


@pytest.mark.slow
def test_plugins_command_lists_kind_name_and_distribution():
    out = subprocess.run([sys.executable, "-m", "morphdev.plugins"], capture_output=True, text=True, check=True)
    lines = out.stdout.splitlines()
    assert lines[0].split() == ["kind", "name", "plugin", "distribution"]
    assert any(line.split()[:2] == ["growth", "linear"] and line.split()[-1] == "morphdev" for line in lines)


@pytest.mark.slow
def test_allow_list_loads_only_named_plugins():
    code = "from morphdev.plugins import get_registry; print(sorted({e.plugin for e in get_registry().entries()}))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**__import__("os").environ, "MORPHDEV_PLUGINS": "growth"})
    assert out.stdout.strip() == "['growth']"


@pytest.mark.slow
def test_a_plugin_that_fails_to_import_is_named_and_the_others_still_load(tmp_path):
    dist = tmp_path / "broken_plugin-0.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: broken-plugin\nVersion: 0.0\n")
    (dist / "entry_points.txt").write_text("[morphdev]\nbroken = no_such_module_for_morphdev\n")
    code = (
        "from morphdev.plugins import get_registry; r = get_registry();"
        "print(sorted(r.failed)); print('linear' in r.names('growth'))"
    )
    import os

    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert out.stdout.split() == ["['broken']", "True"]
    assert "broken" in out.stderr and "failed to load" in out.stderr
