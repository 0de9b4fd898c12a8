"""docs/plugins.md's example plugin, written from the page alone and run for real.

The page's fenced blocks that start with ``# file: <path>`` are the files of the package
``morphdev-stretch`` (a morphology written from scratch, a growth schedule, a hook and their
options). The tests write exactly them into a folder, install it with pip into a directory of
its own (the test venv stays as it is), and run it: the registry and ``--help`` see its
options, a short run on MuJoCo writes the morphology's growth quantity into history.csv and
the hook's log, a bad value is refused in one line, and every engine holds the body's growth
joint at its setpoint.
"""
from __future__ import annotations

import csv
import importlib
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT, run_cli

PAGE = ROOT / "docs" / "plugins.md"
FILES = {"pyproject.toml", "morphdev_stretch/__init__.py", "morphdev_stretch/morphology.py",
         "morphdev_stretch/growth.py", "morphdev_stretch/growthlog.py",
         "morphdev_stretch/conf/morph/stretch.yaml", "morphdev_stretch/conf/growth/sqrt.yaml"}


def fenced_blocks() -> list[tuple[str, str]]:
    """(language, content) of every fenced block of docs/plugins.md."""
    return re.findall(r"^```(\w*)\n(.*?)^```", PAGE.read_text(), flags=re.S | re.M)


def plugin_files_from_docs() -> dict[str, str]:
    """The page's blocks whose first line is ``# file: <path>``: path -> content."""
    files = {}
    for _, block in fenced_blocks():
        first, _, _ = block.partition("\n")
        if first.startswith("# file: "):
            path = first.removeprefix("# file: ").strip()
            assert path not in files, f"docs/plugins.md gives {path} twice"
            files[path] = block
    return files


def write_plugin(folder: Path) -> Path:
    for rel, content in plugin_files_from_docs().items():
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        (folder / rel).write_text(content)
    return folder


def test_the_page_holds_the_whole_plugin_and_every_python_example_is_part_of_it():
    assert set(plugin_files_from_docs()) == FILES
    # Every Python example is a file of the plugin, so every one is run below.
    untested = [block.partition("\n")[0] for lang, block in fenced_blocks()
                if lang == "python" and not block.startswith("# file: ")]
    assert not untested, f"Python examples of docs/plugins.md no test runs: {untested}"


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> dict:
    """The plugin of the page, pip-installed into a directory of its own: the environment
    (``PYTHONPATH``) a subprocess needs to load it through its entry point."""
    tmp = tmp_path_factory.mktemp("stretch")
    src, target = write_plugin(tmp / "morphdev-stretch"), tmp / "site-packages"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
                    "--no-compile", "--target", str(target), str(src)],
                   check=True, capture_output=True, text=True, timeout=180)
    return {"PYTHONPATH": os.pathsep.join(p for p in (str(target), os.environ.get("PYTHONPATH")) if p)}


@pytest.mark.slow
def test_the_plugin_written_from_the_docs_runs_on_mujoco(installed, tmp_path):
    r = run_cli("--help", cwd=tmp_path, env=installed)
    options = dict(line.split(": ", 1) for line in r.stdout.splitlines() if line.startswith(("morph: ", "growth: ")))
    assert "stretch" in options["morph"].split(", ") and "sqrt" in options["growth"].split(", "), r.stdout[:2000]

    run_dir = tmp_path / "run"
    r = run_cli("morph=stretch", "growth=sqrt", "growth.until=4", "generations=3", "learner.population=4",
                "sim=mujoco", "evaluator=serial", "record=false", f"hydra.run.dir={run_dir}",
                cwd=tmp_path, env=installed, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    with open(run_dir / "history.csv", newline="") as fh:
        reader = csv.DictReader(fh)
        rows = list(reader)
    assert reader.fieldnames[:4] == ["generation", "stage", "body_length_m", "best"]
    stages = [float(row["stage"]) for row in rows]
    assert stages == pytest.approx([0.0, 0.5, 0.5 ** 0.5])  # sqrt(g / 4)
    assert [float(row["body_length_m"]) for row in rows] == pytest.approx([0.20 + 0.05 * s for s in stages])
    assert "stage 0.500  body 0.2250 m  best " in r.stdout + r.stderr  # the page's progress line
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["final_body_length_m"] == pytest.approx(0.20 + 0.05 * 0.5 ** 0.5)

    # The hook: one line per generation, the growth quantity and the best fitness of each row.
    with open(run_dir / "growth.tsv", newline="") as fh:
        log = list(csv.reader(fh, delimiter="\t"))
    assert log[0] == ["generation", "body_length_m", "best"]
    assert log[1:] == [[row["generation"], row["body_length_m"], row["best"]] for row in rows]

    r = run_cli("morph=stretch", "growth=sqrt", "growth.until=0", cwd=tmp_path, env=installed)
    assert r.returncode == 2 and r.stderr.strip() == "morphdev: error: growth.until=0: must be >= 1"


@pytest.fixture
def stretch(tmp_path, monkeypatch):
    """The page's morphology module, imported from the written files (not installed)."""
    write_plugin(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in [m for m in sys.modules if m.startswith("morphdev_stretch")]:
        monkeypatch.delitem(sys.modules, name)
    module = importlib.import_module("morphdev_stretch.morphology")
    yield module
    for name in [m for m in sys.modules if m.startswith("morphdev_stretch")]:
        del sys.modules[name]


def test_the_body_from_the_docs_has_one_growth_joint_and_four_controls(stretch):
    config = stretch.StretchConfig()  # its defaults, as the option file gives them
    morph = stretch.StretchMorphology(config)
    small, grown = morph.body(0.0), morph.body(1.0)
    assert small.n_controls == grown.n_controls == 4
    assert [j.name for j in grown.growth_joints] == ["spine"]
    assert small.setpoint("spine") == 0.0 and grown.setpoint("spine") == pytest.approx(config.stroke)
    assert morph.growth_quantity(1.0) == pytest.approx(0.20 + config.stroke)
    assert small.structure_key() == grown.structure_key()  # one compiled model serves every stage


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["mujoco", "pybullet", "dart", "ode"])
def test_every_engine_holds_the_spine_of_the_docs_body_at_its_setpoint(stretch, engine):
    if engine == "ode":  # the system's libode, loaded by ctypes: no module to import
        from morphdev_plugins.ode import binding

        try:
            binding.load()
        except binding.OdeMissing as err:
            pytest.skip(str(err))
    else:
        pytest.importorskip({"mujoco": "mujoco", "pybullet": "pybullet", "dart": "dartpy"}[engine])
    from morphdev.episode import EpisodeConfig
    from morphdev.plugins import get_registry

    morph = stretch.StretchMorphology(stretch.StretchConfig())
    body = morph.body(1.0)
    episode = EpisodeConfig(control_steps=5)
    sim = get_registry().build("simulator", engine, {}, prefix="sim", episode=episode)
    try:
        traj = sim.trajectory(body, np.zeros((episode.control_steps, body.n_controls)))
        result = sim.simulate_batch(body, np.zeros((1, episode.control_steps, body.n_controls)))
    finally:
        sim.close()
    assert not result.unstable.any()
    at = {name: traj.positions[:, i] for i, name in enumerate(traj.link_names)}
    # the rear half's centre behind the front's: a half's length plus the spine's setpoint
    gap = at["front"][:, 0] - at["rear"][:, 0]
    assert gap == pytest.approx(stretch.HALF[0] + body.setpoint("spine"), abs=0.002), engine


@pytest.mark.slow
def test_the_check_command_describes_stands_and_draws_the_docs_body(installed, tmp_path):
    """python -m morphdev.check on the page's morphology, loaded through its entry point."""
    r = run_cli("morph=stretch", "--sims", "mujoco,pybullet,dart", cwd=tmp_path, env=installed, module="morphdev.check",
                timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    out = r.stdout
    assert ("morph=stretch (plugin stretch) at stage 0: body stretch, 6 links, 5 joints (4 controlled, 1 growth), "
            "total mass 1.0000 kg, body 0.2000 m") in out
    assert "body 0.2500 m" in out  # stage 1: the halves stroke apart
    assert "lowest point 1.0 mm above the ground (link front)" in out
    assert re.search(r"^    spine +prismatic  growth   \(-1\.0, 0\.0, 0\.0\)  \[0, 0\.05\] m  50 N, held at 0\.0500 m$",
                     out, flags=re.M), out
    assert "controls (4, the controller's outputs in order): front_left_swing, front_right_swing, rear_left_swing, " \
           "rear_right_swing" in out
    for engine in ("mujoco", "pybullet", "dart"):
        assert out.count(f"    {engine}: stands: root height") == 2, out[-2000:]
    assert (tmp_path / "check-stretch-stage0.png").stat().st_size > 10_000
    assert (tmp_path / "check-stretch-stage1.png").stat().st_size > 10_000
