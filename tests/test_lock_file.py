"""``.morphdev.lock`` exists only while a process runs the directory: a finished or stopped
run removes it, and a process that opened the file just before its holder removed it locks
the new one instead of the removed one."""
from __future__ import annotations

import os

import pytest

from morphdev import rundir
from tests.conftest import run_history


def test_a_finished_run_leaves_no_lock_file(tmp_path):
    run = tmp_path / "run"
    run_history(["generations=2", "learner.population=4"], run)
    assert (run / "summary.json").exists()
    assert not (run / rundir.LOCK_FILE).exists()
    assert {p.name for p in run.iterdir()} >= {"history.csv", "best.json", "checkpoint.json", "summary.json"}


def test_the_lock_is_held_in_the_block_and_its_file_removed_after(tmp_path):
    with rundir.locked(tmp_path):
        holder = (tmp_path / rundir.LOCK_FILE).read_text().split()
        assert holder[0] == str(os.getpid())
    assert not (tmp_path / rundir.LOCK_FILE).exists()
    # one taken earlier by this process (the command line's precheck) is let go of as well
    rundir.lock(tmp_path)
    with rundir.locked(tmp_path):
        assert (tmp_path / rundir.LOCK_FILE).exists()
    assert not (tmp_path / rundir.LOCK_FILE).exists()
    assert rundir.lock(tmp_path) is True  # free again
    rundir.unlock(tmp_path)


def test_a_lock_taken_on_a_file_removed_meanwhile_is_taken_again_on_the_new_one(tmp_path, monkeypatch):
    """The holder removes the file after this process opened it, before it locked it."""
    real_open = os.open
    calls = []

    def open_then_removed(path, flags, mode=0o777):
        fd = real_open(path, flags, mode)
        if str(path).endswith(rundir.LOCK_FILE) and not calls:
            calls.append(path)
            os.unlink(path)  # as the holder does when it lets go
        return fd

    monkeypatch.setattr(rundir.os, "open", open_then_removed)
    assert rundir.lock(tmp_path) is True
    try:
        fd = rundir._held[tmp_path.resolve()]
        assert os.fstat(fd).st_ino == os.stat(tmp_path / rundir.LOCK_FILE).st_ino
        assert calls  # the first file was removed under it
    finally:
        rundir.unlock(tmp_path)


def test_a_second_process_is_refused_while_the_lock_is_held(tmp_path):
    import subprocess
    import sys

    with rundir.locked(tmp_path):
        code = ("import sys; from morphdev import rundir\n"
                "try:\n    rundir.lock(sys.argv[1])\nexcept rundir.RunDirBusy as err:\n    print(err); sys.exit(75)\n")
        out = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True)
        assert out.returncode == 75 and f"pid {os.getpid()} on " in out.stdout
        assert (tmp_path / rundir.LOCK_FILE).exists()
    assert not (tmp_path / rundir.LOCK_FILE).exists()


@pytest.mark.slow
@pytest.mark.parametrize("sig", ["SIGINT"])
def test_a_stopped_run_removes_its_lock_file_too(tmp_path, sig):
    import signal
    from tests.reliability.test_resume import start, wait_for_generation

    run = tmp_path / "run"
    proc = start(["generations=400", "learner.population=6", "record=false", f"hydra.run.dir={run}"], tmp_path)
    wait_for_generation(proc, 1)
    assert (run / rundir.LOCK_FILE).exists()
    proc.send_signal(getattr(signal, sig))
    proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert (run / "checkpoint.json").exists() and not (run / rundir.LOCK_FILE).exists()
