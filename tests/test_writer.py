"""The run's background writer: best.json and the checkpoint are written in order by one thread,
at most one generation behind; a failed write stops the run at the next generation's save or
at the run's end, keeping the last saved generation; the run waits for it before summary.json
and when it stops. Real runs (MuJoCo, NEAT, small sizes), with a real ENOSPC from /dev/full.
"""
from __future__ import annotations

import csv
import json
import os
import threading
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from morphdev import checkpoint, hookimpl
from morphdev.experiment import plan, run_experiment
from morphdev.plugins import get_plugin_manager
from morphdev.rundir import RunDir, WriteFailed, finished
from morphdev.writer import Writer

CFG = {
    "generations": 4, "seed": 3, "progress": False, "record": False,
    "sim": {"name": "mujoco"}, "morph": {"name": "legged"}, "growth": {"name": "linear", "until": 2},
    "learner": {"name": "neat", "population": 6}, "evaluator": {"name": "serial"},
}
needs_dev_full = pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (Linux)")


def on_disk(run_dir: Path) -> dict:
    with open(run_dir / "history.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    ckpt = run_dir / "checkpoint.json"
    return {"rows": len(rows), "checkpoint": json.loads(ckpt.read_text())["generation"] if ckpt.exists() else -1}


def history(run_dir: Path) -> list[list[str]]:
    lines = (run_dir / "history.csv").read_text().splitlines()
    wall = lines[0].split(",").index("wall_s")
    return [[v for i, v in enumerate(line.split(",")) if i != wall] for line in lines]


def writer_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name.startswith("morphdev-writer")]


class Watch:
    """A third-party plugin: what is on disk at each hook; ``full_at``: from that generation's
    save on, the checkpoint's temp file is /dev/full (every write to it fails with ENOSPC);
    ``stop_at``: Ctrl-C at the end of that generation."""

    def __init__(self, full_at: int | None = None, stop_at: int | None = None):
        self.full_at, self.stop_at = full_at, stop_at
        self.events: list = []

    @hookimpl
    def morphdev_generation_save(self, generation, run):
        self.events.append(("save", generation, on_disk(run.path), run.last_saved))
        if generation == self.full_at:
            os.symlink("/dev/full", run.path / "checkpoint.json.tmp")

    @hookimpl
    def morphdev_generation_end(self, generation, run):
        self.events.append(("end", generation))
        if generation == self.stop_at:
            raise KeyboardInterrupt

    @hookimpl
    def morphdev_run_end(self, run, summary):
        self.events.append(("run_end", summary is not None, on_disk(run.path), run.last_saved,
                            (run.path / "summary.json").exists()))


@pytest.fixture
def watch():
    pm = get_plugin_manager()
    made = []

    def make(**kw):
        made.append(Watch(**kw))
        pm.register(made[-1])
        return made[-1]

    yield make
    for plugin in made:
        pm.unregister(plugin)


@pytest.fixture
def writes(monkeypatch):
    """Every best.json and checkpoint write: (file, generation, thread name), in order."""
    seen = []
    write_best, write_ckpt = RunDir.write_best_text, checkpoint.write

    def best(self, text):
        seen.append(("best", json.loads(text)["generation"], threading.current_thread().name))
        write_best(self, text)

    def ckpt(run_dir, text):
        seen.append(("checkpoint", json.loads(text)["generation"], threading.current_thread().name))
        write_ckpt(run_dir, text)

    monkeypatch.setattr(RunDir, "write_best_text", best)
    monkeypatch.setattr(checkpoint, "write", ckpt)
    return seen


def test_the_writer_thread_writes_best_then_checkpoint_one_generation_behind_and_flushes_at_the_end(
        tmp_path, watch, writes):
    spy = watch()
    run_dir = tmp_path / "run"
    summary = run_experiment(plan(OmegaConf.create(CFG)), run_dir, CFG)
    assert {name.split("_")[0] for _, _, name in writes} == {"morphdev-writer"}  # none on the main thread
    checkpoints = [g for kind, g, _ in writes if kind == "checkpoint"]
    assert checkpoints == [0, 1, 2, 3]
    for i, (kind, g, _) in enumerate(writes):
        if kind == "best":  # a generation's best.json comes right before its checkpoint
            assert writes[i + 1][:2] == ("checkpoint", g)
    saves = [e for e in spy.events if e[0] == "save"]
    for g, (_, generation, disk, last_saved) in enumerate(saves):
        # the previous generation's checkpoint is on disk, this one's row already in history.csv
        assert (generation, disk, last_saved) == (g, {"rows": g + 1, "checkpoint": g - 1}, g - 1)
    # the run waited for the last checkpoint before summary.json
    assert spy.events[-1] == ("run_end", True, {"rows": 4, "checkpoint": 3}, 3, True)
    assert finished(run_dir) and summary["generations"] == 4
    assert not writer_threads()


@needs_dev_full
def test_a_failed_background_write_stops_the_run_at_the_next_save_keeping_the_last_generation(
        tmp_path, watch, capsys):
    spy = watch(full_at=1)
    run_dir = tmp_path / "run"
    with pytest.raises(SystemExit) as stop:
        run_experiment(plan(OmegaConf.create(CFG)), run_dir, CFG)
    assert stop.value.code == 74
    # generation 1's checkpoint failed in the writer while generation 2 ran; generation 2's save never came
    assert [e[:2] for e in spy.events] == [("save", 0), ("end", 0), ("save", 1), ("end", 1), ("run_end", False)]
    assert spy.events[-1][2:] == ({"rows": 1, "checkpoint": 0}, 0, False)  # generation 1's row cut off
    line = capsys.readouterr().err.strip()
    assert line.startswith(f"morphdev: error: cannot write {run_dir / 'checkpoint.json'}: No space left on device;")
    assert "generations up to 0 are saved" in line
    assert not (run_dir / "checkpoint.json.tmp").is_symlink()  # the failed temp file is gone: room again
    assert not writer_threads()
    # the same run again resumes and ends as an uninterrupted one
    spy.full_at = None
    straight = tmp_path / "straight"
    run_experiment(plan(OmegaConf.create(CFG)), straight, CFG)
    run_experiment(plan(OmegaConf.create(CFG)), run_dir, CFG)
    assert history(run_dir) == history(straight)
    assert (run_dir / "best.json").read_text() == (straight / "best.json").read_text()


@needs_dev_full
def test_a_failed_write_of_the_last_generation_is_found_before_summary_json(tmp_path, watch, capsys):
    spy = watch(full_at=3)
    run_dir = tmp_path / "run"
    with pytest.raises(SystemExit) as stop:
        run_experiment(plan(OmegaConf.create(CFG)), run_dir, CFG)
    assert stop.value.code == 74
    assert spy.events[-1] == ("run_end", False, {"rows": 3, "checkpoint": 2}, 2, False)
    assert "generations up to 2 are saved" in capsys.readouterr().err


def test_ctrl_c_lets_the_generation_on_its_way_to_disk_finish_and_names_it(tmp_path, watch, capsys):
    watch(stop_at=1)  # right after generation 1's files were queued
    run_dir = tmp_path / "run"
    with pytest.raises(SystemExit) as stop:
        run_experiment(plan(OmegaConf.create(CFG)), run_dir, CFG)
    assert stop.value.code == 130
    assert on_disk(run_dir) == {"rows": 2, "checkpoint": 1}
    assert "generations up to 1 are saved" in capsys.readouterr().err
    assert not writer_threads()


def test_batches_run_in_order_one_in_flight_and_an_error_comes_back_once_on_the_main_thread():
    writer, done = Writer(), []
    gate = threading.Event()

    def batch(g, fail=False):
        def run():
            if g == 0:
                gate.wait()
            done.append((g, threading.current_thread().name))
            if fail:
                raise WriteFailed(Path("checkpoint.json"), OSError(28, "No space left on device"))
        return run

    writer.submit(0, batch(0))
    assert writer.saved == -1  # in flight
    threading.Timer(0.05, gate.set).start()
    writer.submit(1, batch(1, fail=True))  # waits for batch 0 first
    assert done[0][0] == 0 and done[0][1].startswith("morphdev-writer") and writer.saved >= 0
    with pytest.raises(WriteFailed):
        writer.wait()
    with pytest.raises(WriteFailed):
        writer.submit(2, batch(2))  # nothing is written after a failed batch
    assert [g for g, _ in done] == [0, 1] and writer.saved == 0
    assert isinstance(writer.close(), WriteFailed)
    assert not writer_threads()


def test_the_recorder_re_simulates_only_the_generations_it_records(tmp_path, monkeypatch):
    from morphdev_plugins.mujoco.simulator import MujocoSimulator

    resimulated = []
    trajectory = MujocoSimulator.trajectory

    def counted(self, body, targets):
        resimulated.append(len(resimulated))
        return trajectory(self, body, targets)

    monkeypatch.setattr(MujocoSimulator, "trajectory", counted)
    cfg = {**CFG, "generations": 5, "record": {"name": "rerun", "every": 3, "file": "recording.rrd"}}
    run_experiment(plan(OmegaConf.create(cfg)), tmp_path / "run", cfg)
    from morphdev_plugins.rerun.reader import read_episodes

    assert sorted(read_episodes(tmp_path / "run" / "recording.rrd")) == [0, 3, 4]  # every 3rd and the last
    assert len(resimulated) == 3  # one episode each, none for the other generations
