"""The example third-party plugin (plugins/example-thirdparty, distribution morphdev-spider).

It is installed the way a user installs a plugin (pip, its own pyproject.toml), but into a
temporary target directory put on PYTHONPATH, so the test venv stays as it was: morphdev
must find its entry point, its factories and the YAML options it ships, with no change to
morphdev itself.
"""
from __future__ import annotations

import csv
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT, install_plugin, run_cli, with_plugin

SOURCE = ROOT / "plugins" / "example-thirdparty"


@pytest.fixture(scope="module")
def spider_path(tmp_path_factory) -> str:
    yield from install_plugin(tmp_path_factory, "example-thirdparty")


@pytest.mark.slow
def test_not_installed_by_default(tmp_path):
    r = run_cli("morph=spider", cwd=tmp_path)
    assert r.returncode == 2
    assert "morphdev: error: morph=spider: unknown option; known: " in r.stderr and "spider" not in r.stderr.split("known:")[1]


@pytest.mark.slow
def test_installed_files_and_registry(spider_path, tmp_path):
    conf = Path(spider_path) / "morphdev_spider" / "conf"
    assert (conf / "morph" / "spider.yaml").is_file() and (conf / "growth" / "staircase.yaml").is_file()
    r = run_cli(cwd=tmp_path, env=with_plugin(spider_path), module="morphdev.plugins")
    assert r.returncode == 0, r.stderr
    rows = {tuple(line.split()[:2]): line.split() for line in r.stdout.splitlines()[1:]}
    assert rows[("morphology", "spider")][2:] == ["spider", "morphdev-spider"]
    assert rows[("growth", "staircase")][2:] == ["spider", "morphdev-spider"]
    assert rows[("morphology", "legged")][3] == "morphdev"  # the built-ins are still there


@pytest.mark.slow
def test_help_and_errors_see_the_plugins_options(spider_path, tmp_path):
    env = with_plugin(spider_path)
    r = run_cli("--help", cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr
    groups = dict(line.split(": ", 1) for line in r.stdout.splitlines() if line.startswith(("morph: ", "growth: ")))
    assert "spider" in groups["morph"].split(", ") and "staircase" in groups["growth"].split(", ")
    r = run_cli("morph=spidr", cwd=tmp_path, env=env)
    assert r.returncode == 2 and r.stderr.strip() == (
        "morphdev: error: morph=spidr: unknown option; known: hexapod, octopod, quadruped, spider")
    # The plugin's schema validates its YAML keys like a built-in's.
    r = run_cli("morph=spider", "morph.edge_legs=[1,1,1]", cwd=tmp_path, env=env)
    assert r.returncode == 2 and "morph.edge_legs=[1, 1, 1]: needs 4 counts" in r.stderr
    r = run_cli("growth=staircase", "growth.steps=100", cwd=tmp_path, env=env)
    assert r.returncode == 2 and "growth.steps=100: must be <= growth.until=60" in r.stderr


@pytest.mark.slow
def test_tiny_experiment_with_the_spider(spider_path, tmp_path):
    run_dir = tmp_path / "run"
    r = run_cli("morph=spider", "growth=staircase", "growth.until=2", "growth.steps=2", "generations=3",
                "learner.population=6", f"hydra.run.dir={run_dir}", cwd=tmp_path, env=with_plugin(spider_path),
                timeout=240)
    assert r.returncode == 0, r.stderr[-3000:]
    with open(run_dir / "history.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(row["stage"]) for row in rows] == [0.0, 0.5, 1.0]  # the staircase's jumps
    assert [float(row["leg_length_m"]) for row in rows] == pytest.approx([0.10, 0.1375, 0.175])
    assert all(np.isfinite(float(row["best"])) for row in rows)
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["names"]["morph"] == "spider" and summary["names"]["growth"] == "staircase"
    assert summary["evaluations"] == 18
    # Plugin search paths are not saved as overrides: the run resumes wherever the plugin lives.
    assert not any("searchpath" in o for o in (run_dir / ".hydra" / "overrides.yaml").read_text().splitlines())


@pytest.fixture
def spider_module(spider_path):
    sys.path.insert(0, spider_path)
    try:
        from morphdev_spider.morphology import SpiderConfig, SpiderMorphology

        yield SpiderMorphology, SpiderConfig
    finally:
        sys.path.remove(spider_path)
        for name in [m for m in sys.modules if m.startswith("morphdev_spider")]:
            del sys.modules[name]


@pytest.mark.slow
def test_spider_layout(spider_module):
    Spider, Config = spider_module
    body = Spider(Config()).body(0.0)
    coxae = {link.name: link for link in body.links if link.name.endswith("_coxa")}
    assert list(coxae) == [f"{leg}_coxa" for leg in ("front0", "back0", "left0", "left1", "right0", "right1")]
    assert coxae["front0_coxa"].origin == (0.15, 0.0, 0.0) and coxae["back0_coxa"].origin == (-0.15, 0.0, 0.0)
    assert coxae["left0_coxa"].origin == (0.0375, 0.15, 0.0) and coxae["right1_coxa"].origin == (-0.0375, -0.15, 0.0)
    assert body.n_controls == 12 and body.total_mass == pytest.approx(2.0 + 6 * 3 * 0.25)
    # Each lift axis is horizontal and perpendicular to the leg's outward direction.
    for link in body.links:
        if link.name.endswith("_femur"):
            d = np.array(link.origin) / np.linalg.norm(link.origin)
            assert link.joint.axis[2] == 0 and abs(np.dot(link.joint.axis, d)) < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["mujoco", "pybullet", "dart"])
def test_every_backend_compiles_the_spider_and_it_stands(spider_module, backend):
    """The public Body conventions suffice: each engine builds it; it stands on straight legs."""
    from morphdev.episode import EpisodeConfig
    from morphdev.plugins import get_registry

    if backend not in get_registry().names("simulator"):
        pytest.skip(f"{backend} backend not registered")
    Spider, Config = spider_module
    ep = EpisodeConfig(control_steps=10)
    sim = get_registry().build("simulator", backend, {}, prefix="sim", episode=ep)
    try:
        for stage in (0.0, 1.0):
            body = Spider(Config(edge_legs=[1, 1, 1, 1])).body(stage)
            assert sim.model_mass(body) == pytest.approx(body.total_mass)
            traj = sim.trajectory(body, np.zeros((ep.control_steps, body.n_controls)))
            assert traj.positions[-1, 0, 2] == pytest.approx(0.05 + body.extension, abs=0.003)
            targets = body.targets_from_unit(np.random.default_rng(1).random((2, ep.control_steps, body.n_controls)))
            result = sim.simulate_batch(body, targets)
            assert not result.unstable.any() and np.all(np.isfinite(result.front_end))
    finally:
        sim.close()


# --- plugin tracing and the allow-list (morphdev/plugins.py) --------------------------------

@pytest.mark.slow
def test_trace_names_loaded_plugins_and_hook_calls(spider_path, tmp_path):
    env = {**with_plugin(spider_path), "MORPHDEV_TRACE_PLUGINS": "1"}
    r = run_cli("morph=spider", "generations=1", "learner.population=4", f"hydra.run.dir={tmp_path / 'run'}",
                cwd=tmp_path, env=env, timeout=240)
    assert r.returncode == 0, r.stderr[-3000:]
    err = r.stderr.splitlines()
    assert "[morphdev plugins] loaded spider from morphdev-spider (morphdev_spider)" in err
    assert "[morphdev plugins] loaded legged from morphdev (morphdev_plugins.legged)" in err
    assert "[morphdev plugins] spider: morphdev_register ran" in err
    assert "[morphdev hooks]   morphdev_config_dirs [hook]" in err
    assert any(line.startswith("[morphdev hooks]   finish morphdev_config_dirs --> ") and "morphdev_spider" in line
               for line in err)
    assert "[morphdev hooks]   morphdev_generation_end [hook]" in err
    # Without the variable: silence.
    r = run_cli(cwd=tmp_path, env=with_plugin(spider_path), module="morphdev.plugins")
    assert "[morphdev" not in r.stderr


@pytest.mark.slow
def test_allow_list_loads_only_the_named_plugins(spider_path, tmp_path):
    env = {**with_plugin(spider_path), "MORPHDEV_PLUGINS": "spider,growth", "MORPHDEV_TRACE_PLUGINS": "1"}
    r = run_cli(cwd=tmp_path, env=env, module="morphdev.plugins")
    assert r.returncode == 0, r.stderr
    plugins = {line.split()[2] for line in r.stdout.splitlines()[1:]}
    assert plugins == {"spider", "growth"}
    assert "[morphdev plugins] skipped mujoco (not in MORPHDEV_PLUGINS)" in r.stderr.splitlines()
    # A run that needs an excluded plugin fails with the one-line error naming what is known:
    # the options an excluded plugin ships are gone with it.
    r = run_cli("morph=spider", cwd=tmp_path, env={**with_plugin(spider_path), "MORPHDEV_PLUGINS": "spider,growth"})
    assert r.returncode == 2
    assert re.fullmatch(r"morphdev: error: \w+=\w+: unknown option; known: none", r.stderr.strip()), r.stderr
