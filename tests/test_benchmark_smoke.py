"""The benchmark runs end to end in its smoke mode and writes its table (never a timing test)."""
from __future__ import annotations

import subprocess
import sys

import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.slow  # runs the benchmark in a subprocess

pytest.importorskip("mujoco")


def test_benchmark_smoke_writes_the_results_table(tmp_path):
    out = tmp_path / "results.md"
    proc = subprocess.run(
        [sys.executable, "-m", "benchmarks", "--smoke", "--out", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f"wrote {out}" in proc.stdout
    text = out.read_text()
    for needle in ("# Benchmark results", "### mujoco / quadruped", "raw: python mj_step", "raw: 2 processes",
                   "| serial |", "batched x2", "pool x2", "b/a", "1 vs 2 workers/threads",
                   "outside simulation", "Default run", "Peak RSS"):
        assert needle in text, needle
    assert "| bitwise |" in text  # every evaluator agreed with serial on the same controllers


def test_lifetime_benchmark_smoke_writes_its_section(tmp_path):
    out = tmp_path / "results.md"
    out.write_text("# Benchmark results\n")
    proc = subprocess.run(
        [sys.executable, "-m", "benchmarks.lifetime", "--episodes", "2", "--repeats", "1", "--engines", "mujoco",
         "--out", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = out.read_text()
    assert text.startswith("# Benchmark results\n") and "Growth within the lifetime against a fixed body" in text
    row = next(line for line in text.splitlines() if line.startswith("| mujoco |"))
    assert row.endswith("| bitwise |")  # a plan holding the body's own setpoints is the fixed body


def test_gaits_benchmark_smoke_writes_its_section(tmp_path):
    """One gait (a made-up one, so that the test needs no folder outside the repository), MuJoCo, 2 replays."""
    import numpy as np

    from morphdev.plugins import get_registry

    body = get_registry().build("morphology", "legged", {"legs": 4, "layout": "scene"}, prefix="morph").body(1.0)
    names = [j.name for j in body.controlled]
    k = np.arange(30)[:, None]
    gait = 0.6 * np.sin(k + np.arange(len(names))[None, :] * np.pi / 2)
    gaits = tmp_path / "gaits"
    gaits.mkdir()
    rows = [",".join(names)] + [",".join(f"{x:.6f}" for x in row) for row in gait]
    (gaits / "walk.csv").write_text("\n".join(rows) + "\n")
    (gaits / "vrep_fitness.csv").write_text("file,morph,vrep_head_x_m\nwalk.csv,quadruped,1.0\n")
    out = tmp_path / "results.md"
    out.write_text("# Benchmark results\n")
    proc = subprocess.run(
        [sys.executable, "-m", "benchmarks.gaits", "--gaits", str(gaits), "--engines", "mujoco", "--replays", "2",
         "--out", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = out.read_text()
    assert text.startswith("# Benchmark results\n")
    assert "<!-- gaits-benchmark -->" in text and "<!-- /gaits-benchmark -->" in text
    assert "Replays are chaotic" in text and "2 replays each" in text
    for header in ("| engine | gait (robot) | V-REP head x (m) | mean head x (m) | std (m) | min .. max (m) | unstable "
                   "| ratio mean / V-REP |",
                   "| engine | quadruped | mean ratio | every gait >= 0.85 |",
                   "| engine | gait | body's lowest corner (mm) | body centre mean / lowest (mm) "
                   "| feet's lowest corner (mm) | largest tilt (deg) | feet's slip (m) | servo saturation (replay 0) "
                   "| servo tracking (replay 0) | growth sag mean / max (mm) | s |"):
        assert header in text, header
    rows = [line for line in text.splitlines() if line.startswith("| mujoco |")]
    assert len(rows) == 3  # the gait's row, the engine's ratios, the diagnostics
    cells = rows[0].split(" | ")
    assert cells[1] == "walk.csv (quadruped)" and cells[2] == "1.000"
    low, high = (float(x) for x in cells[5].split(" .. "))
    assert low <= float(cells[3]) <= high  # the mean lies within the replays' range


def test_likeness_cost_benchmark_times_each_setting(tmp_path):
    """MuJoCo, one random controller per robot, one repeat: the three variants of the preset."""
    out = tmp_path / "results.md"
    out.write_text("# Benchmark results\n")
    proc = subprocess.run(
        [sys.executable, "-m", "benchmarks.likeness_cost", "--engines", "mujoco", "--episodes", "1", "--repeats", "1",
         "--out", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = out.read_text()
    assert "<!-- likeness-cost-benchmark -->" in text and "<!-- /likeness-cost-benchmark -->" in text
    rows = [line.split(" | ") for line in text.splitlines() if line.startswith("| mujoco |")]
    assert [r[1] for r in rows] == ["quadruped", "hexapod", "octopod"]
    for r in rows:
        before, given, now = float(r[2]), float(r[3]), float(r[5])
        assert min(before, given, now) > 0
        assert float(r[4]) == pytest.approx(given / before, abs=0.006)


def test_gaits_benchmark_runs_the_presets_episode_unless_told():
    """No --preroll: the preset's own preroll (no override; the main section); --preroll 0 is
    its own section; --set gives one engine's sim key and refuses anything else in one line."""
    import argparse

    from benchmarks import gaits
    from morphdev.replay import compose_config

    assert gaits.overrides_for("quadruped", "mujoco") == ["+experiment=paper", "growth=none", "morph=quadruped",
                                                         "sim=mujoco"]
    assert compose_config(gaits.overrides_for("quadruped", "mujoco")).episode.preroll_steps == 10
    assert gaits.overrides_for("quadruped", "ode", 0, {"ode": {"seed": "3"}, "dart": {"x": "1"}})[-2:] == [
        "episode.preroll_steps=0", "sim.seed=3"]
    assert gaits.markers(None) == (gaits.BEGIN, gaits.END) and gaits.markers(0) != gaits.markers(None)
    parser = argparse.ArgumentParser()
    assert gaits.parse_sets(["ode.seed=3", "ode.solver=step"], parser) == {"ode": {"seed": "3", "solver": "step"}}
    with pytest.raises(SystemExit):
        gaits.parse_sets(["seed=3"], parser)


def test_the_raw_ode_loop_is_the_backends_episode():
    """benchmarks/raw.py's ODE loop (the engine calls alone) ends every episode where the backend's
    own does, bit for bit, with and without the preroll: the limit is the same physics."""
    import dataclasses

    import numpy as np

    from benchmarks.raw import ode_loop
    from morphdev.episode import EpisodeConfig
    from morphdev.evaluator import SimulatorSpec
    from morphdev.plugins import get_registry

    try:
        from morphdev_plugins.ode import binding

        binding.load()
    except ImportError as err:
        pytest.skip(str(err))
    body = get_registry().build("morphology", "legged", {}, "morph").body(0.5)
    lo, hi = body.control_ranges()
    targets = lo + np.random.default_rng(0).random((2, 30, body.n_controls)) * (hi - lo)
    for preroll in (0, 10):
        sim = SimulatorSpec("ode", {}, dataclasses.asdict(EpisodeConfig(preroll_steps=preroll))).build()
        try:
            ours = sim.simulate_batch(body, targets)
            assert np.array_equal(ode_loop(sim, body, targets), ours.front_end), preroll
        finally:
            sim.close()
