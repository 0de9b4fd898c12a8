"""The whole-run benchmark runs the raw engine on the framework's own episodes (never a timing test)."""
from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

from tests.conftest import ROOT

pytest.importorskip("mujoco")


def test_raw_rollout_ends_where_the_backend_does_and_the_check_sees_a_difference():
    from benchmarks.framework import RandomControllers, targets_of
    from benchmarks.raw import mujoco_rollout
    from benchmarks.whole_run import _same_episodes
    from morphdev.episode import EpisodeConfig
    from morphdev.evaluator import SimulatorSpec
    from morphdev.plugins import get_registry

    episode = EpisodeConfig()
    sim = SimulatorSpec("mujoco", {}, {}).build()
    try:
        body = get_registry().build("morphology", "legged", {"legs": 4}).body(0.5)
        targets = targets_of(body, RandomControllers(3, body.n_controls, seed=1), episode)
        result = sim.simulate_batch(body, targets, threads=2)
        qpos = mujoco_rollout(sim, body, targets, 2)
        assert _same_episodes(sim, body, qpos, result) == (3, 0)
        # The check is not a tautology: other final states are seen as other episodes.
        moved = qpos.copy()
        moved[1, 0] += 1e-9
        assert _same_episodes(sim, body, moved, result) == (3, 1)
        other = mujoco_rollout(sim, body, targets[::-1].copy(), 2)
        assert _same_episodes(sim, body, other, result)[1] == 2  # episodes 0 and 2 swapped
    finally:
        sim.close()


@pytest.mark.slow  # whole runs in a subprocess (its own registry)
def test_smoke_whole_run_has_the_raw_engine_on_the_same_episodes(tmp_path):
    out = tmp_path / "results.md"
    proc = subprocess.run(
        [sys.executable, "-m", "benchmarks.whole_run", "--smoke", "--config", "default",
         "--config", "+experiment=paper", "--out", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = [line for line in proc.stdout.splitlines() if line.startswith("whole run [")]
    assert len(lines) == 2, proc.stdout
    for line in lines:
        episodes = int(re.search(r"(\d+) episodes", line).group(1))
        same, compared = map(int, re.search(r"same episodes: (\d+) of (\d+)", line).groups())
        assert episodes > 0 and compared > 0 and same == compared, line
        ratio = float(re.search(r"ratio ([\d.]+)", line).group(1))
        assert np.isfinite(ratio) and ratio > 0
    text = out.read_text()
    for needle in ("<!-- whole-run-benchmark -->", "## Whole run", "| default |", "| +experiment=paper |",
                   "growing/grown", "The paper study", "whole study, one core", "whole study, this machine"):
        assert needle in text, needle
