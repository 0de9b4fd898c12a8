"""Recordings: read back with rerun's own reader; replay reproduces the stored fitness."""
import json
from collections import Counter

import numpy as np
import pytest
from rerun.chunk import RrdReader

from morphdev.replay import main as replay_main


def read(path):
    """Rows per entity, the timelines, and the sim_time values of the episode entity."""
    rows, timelines, links_gen = Counter(), set(), []
    for chunk in RrdReader(path).stream():
        rows[chunk.entity_path] += chunk.num_rows
        timelines |= set(chunk.timeline_names)
        if chunk.entity_path == "/episode/links":
            batch = chunk.to_record_batch()
            links_gen += batch.column("generation").to_pylist()
            sizes = batch.column("Boxes3D:half_sizes").to_pylist()
            assert all(len(s) == 13 for s in sizes)  # quadruped: body + 12 segments per frame
    return rows, timelines, links_gen


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from tests.conftest import run_cli

    tmp = tmp_path_factory.mktemp("rec")
    run = tmp / "run"
    out = run_cli("generations=5", "learner.population=6", "growth.until=4", "record.every=2",
                  f"hydra.run.dir={run}", cwd=tmp)
    assert out.returncode == 0, out.stderr
    return run


def test_recording_has_the_entities_timelines_and_frames(run_dir):
    rows, timelines, links_gen = read(run_dir / "recording.rrd")
    assert {"generation", "sim_time"} <= timelines
    for entity in ("/fitness/best", "/fitness/median", "/body/leg_length_m"):
        assert rows[entity] == 5  # every generation
    recorded = [0, 2, 4]  # every 2nd and the last
    frames = 30 + 1  # the start pose and one per control step
    assert rows["/episode/links"] == len(recorded) * frames
    assert sorted(set(links_gen)) == recorded
    for g in recorded:
        assert rows[f"/episodes/g{g:04d}/links"] == frames
    assert rows["/world/ground"] == 1 and rows["/episode/front_path"] == len(recorded) * frames


def test_record_false_writes_no_recording(tmp_path):
    from tests.conftest import run_cli

    out = run_cli("generations=1", "learner.population=4", "record=false", f"hydra.run.dir={tmp_path / 'r'}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "r" / "history.csv").exists() and not (tmp_path / "r" / "recording.rrd").exists()


def test_replay_reproduces_the_stored_fitness(run_dir, capsys):
    best = json.loads((run_dir / "best.json").read_text())
    assert replay_main([str(run_dir)]) == 0
    out = capsys.readouterr().out
    assert f"equal to the stored {best['fitness']:+.6f}" in out
    rows, _, _ = read(run_dir / "replay-mujoco.rrd")
    assert rows["/episode/links"] == 31


def test_replay_on_another_engine_and_stage(run_dir, capsys):
    assert replay_main([str(run_dir), "sim=pybullet", "stage=0", "--no-record"]) == 0
    out = capsys.readouterr().out
    assert "replay on pybullet at stage 0.000: fitness" in out
    value = float(out.split("fitness ")[1].split()[0])
    assert np.isfinite(value)
