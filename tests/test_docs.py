"""The documentation: a strict MkDocs build (broken docs fail `make test`) renders the
committed reference pages and mkdocstrings' Python API. That the committed pages are current:
tests/test_docs_reference.py; the plugin of docs/plugins.md built from the page alone:
tests/test_docs_examples.py."""
from __future__ import annotations

import dataclasses
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, f"mkdocs build --strict failed:\n{r.stdout}\n{r.stderr}"
    yield out
    shutil.rmtree(out, ignore_errors=True)


def text_of(html: Path) -> str:
    return re.sub(r"<[^>]+>", "", html.read_text())


@pytest.mark.slow
def test_every_page_of_the_nav_is_built(site):
    for page in ("getting-started", "concepts", "configuration", "plugins", "morphology", "backends",
                 "learners", "study", "trackers", "reference/configuration", "reference/hooks", "reference/body",
                 "reference/api"):
        assert (site / page / "index.html").is_file(), page


@pytest.mark.slow
def test_configuration_reference_lists_every_builtin_key(site):
    from morphdev.plugins import get_registry

    text = text_of(site / "reference" / "configuration" / "index.html")
    assert "<!-- morphdev:" not in text
    group = {"simulator": "sim", "morphology": "morph", "growth": "growth", "learner": "learner",
             "evaluator": "evaluator", "recorder": "record", "tracker": "tracker"}
    checked = 0
    for entry in get_registry().entries():
        if entry.distribution != "morphdev" or entry.kind not in group or entry.config is None:
            continue
        assert f"{entry.kind} {entry.name}" in text
        for f in dataclasses.fields(entry.config):
            assert f"{group[entry.kind]}.{f.name}" in text, (entry.name, f.name)
            checked += 1
    assert checked > 50
    for key in ("generations", "episode.control_steps", "episode.physics_dt", "morph.range_start_fraction"):
        assert key in text


@pytest.mark.slow
def test_hook_reference_lists_every_hookspec(site):
    from morphdev import hookspecs

    text = text_of(site / "reference" / "hooks" / "index.html")
    specs = [n for n in dir(hookspecs) if hasattr(getattr(hookspecs, n), "morphdev_spec")]
    assert specs and all(f"{n}(" in text for n in specs)
    assert "morphdev.simulator.Simulator" in text and "simulate_batch(" in text


@pytest.mark.slow
def test_the_python_api_is_rendered_by_mkdocstrings(site):
    html = (site / "reference" / "api" / "index.html").read_text()
    assert ":::" not in text_of(site / "reference" / "api" / "index.html")  # every directive was rendered
    for anchor in ("morphdev.body.Body", "morphdev.body.Body.growth_setpoints", "morphdev.body.Joint",
                   "morphdev.hookspecs.morphdev_run_start", "morphdev.growth.GrowthSchedule", "morphdev.config.bounded",
                   "morphdev.run.Run"):
        assert f'id="{anchor}"' in html, anchor
    assert ":meth:" not in html and ":class:" not in html  # the roles became code (docs/griffe_roles.py)
