"""Recordings: read back with rerun's own reader (the raw chunks, and morphdev's episodes from
them); replay reproduces the stored fitness, explains a cross-engine difference and never
overwrites an earlier replay's recording."""
import json
from collections import Counter

import numpy as np
import pytest

from morphdev.replay import main as replay_main


def read(path):
    """Rows per entity, the timelines, and the sim_time values of the episode entity."""
    RrdReader = pytest.importorskip("rerun.chunk").RrdReader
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

    pytest.importorskip("rerun")  # the run records (record=rerun by default)
    tmp = tmp_path_factory.mktemp("rec")
    run = tmp / "run"
    out = run_cli("generations=5", "learner.population=6", "growth.until=4", "record.every=2",
                  f"hydra.run.dir={run}", cwd=tmp)
    assert out.returncode == 0, out.stderr
    return run


@pytest.mark.slow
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


@pytest.mark.slow
def test_record_false_writes_no_recording(tmp_path):
    from tests.conftest import run_cli

    out = run_cli("generations=1", "learner.population=4", "record=false", f"hydra.run.dir={tmp_path / 'r'}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "r" / "history.csv").exists() and not (tmp_path / "r" / "recording.rrd").exists()


@pytest.mark.slow
def test_episodes_read_back_as_the_recorder_wrote_them(tmp_path):
    """A trajectory through RerunRecorder and back through read_episodes: the same boxes."""
    pytest.importorskip("rerun")
    from morphdev.plugins import get_registry
    from morphdev.simulator import Trajectory
    from morphdev_plugins.rerun.reader import read_episodes
    from morphdev_plugins.rerun.recorder import _colour
    from tests.test_morphology import robot

    body = robot(4).body(0.5)
    names = [link.name for link in body.links][::-1]  # not the body's order: the recorder follows the trajectory
    rng = np.random.default_rng(1)
    frames = 7
    quats = rng.normal(size=(frames, len(names), 4))
    quats /= np.linalg.norm(quats, axis=-1, keepdims=True)
    traj = Trajectory(names, np.arange(frames) * 0.1, rng.normal(size=(frames, len(names), 3)), quats,
                      rng.normal(size=(frames, 3)))
    registry = get_registry()
    recorder = registry.entry("recorder", "rerun").factory(registry.config("recorder", "rerun", {}, "record"),
                                                           run_dir=tmp_path, names={})
    recorder.episode(3, body, traj)
    recorder.episode(5, body, traj)
    recorder.close()
    episodes = read_episodes(tmp_path / "recording.rrd")
    assert sorted(episodes) == [3, 5]
    ep = episodes[5]
    np.testing.assert_allclose(ep.times, traj.times, atol=1e-9)
    np.testing.assert_allclose(ep.centers, traj.positions, rtol=1e-6, atol=1e-6)  # float32 in the file
    np.testing.assert_allclose(ep.quaternions, traj.quaternions[..., [1, 2, 3, 0]], rtol=1e-6, atol=1e-6)
    half = np.array([np.asarray(body.link(n).size) / 2 for n in names])
    np.testing.assert_allclose(ep.half_sizes, np.broadcast_to(half, ep.half_sizes.shape), rtol=1e-6)
    assert [tuple(c[:3]) for c in ep.colors[0]] == [_colour(n) for n in names]


@pytest.mark.slow
def test_a_run_recording_reads_back_per_generation(run_dir):
    from morphdev_plugins.rerun.reader import read_episodes

    episodes = read_episodes(run_dir / "recording.rrd")
    assert sorted(episodes) == [0, 2, 4]
    for ep in episodes.values():
        assert ep.centers.shape == (31, 13, 3) and ep.times[0] == 0.0 and ep.times[-1] == pytest.approx(3.0)
        assert np.all(np.diff(ep.times) > 0)


@pytest.mark.slow
def test_replay_reproduces_the_stored_fitness_and_keeps_every_recording(run_dir, capsys):
    best = json.loads((run_dir / "best.json").read_text())
    assert replay_main([str(run_dir)]) == 0
    out = capsys.readouterr().out
    assert f"equal to the stored {best['fitness']:+.6f}" in out and "note:" not in out
    first = run_dir / "replay-mujoco.rrd"
    assert f"recording: {first} " in out
    rows, _, _ = read(first)
    assert rows["/episode/links"] == 31
    before = first.read_bytes()
    assert replay_main([str(run_dir)]) == 0
    out = capsys.readouterr().out
    second = run_dir / "replay-mujoco-2.rrd"
    assert f"recording: {second} " in out and second.exists()
    assert first.read_bytes() == before


@pytest.mark.slow
def test_replay_on_another_engine_says_open_loop_gaits_do_not_transfer(run_dir, capsys):
    assert replay_main([str(run_dir), "sim=pybullet", "stage=0"]) == 0
    out = capsys.readouterr().out
    assert "replay on pybullet at stage 0.000: fitness" in out
    value = float(out.split("fitness ")[1].split()[0])
    assert np.isfinite(value)
    assert "differs by" in out and "on mujoco)" in out
    assert "note: open-loop gaits do not transfer exactly between engines" in out
    # replayed at another stage than the one it was scored at, the other body is named too
    stored = json.loads((run_dir / "best.json").read_text())["stage"]
    other_body = f"note: the controller was scored at stage {stored:.3f}; at stage 0.000 it drives another body"
    assert (other_body in out) == (stored != 0.0)
    path = run_dir / "replay-pybullet_stage0.rrd"
    assert f"recording: {path} " in out and read(path)[0]["/episode/links"] == 31
