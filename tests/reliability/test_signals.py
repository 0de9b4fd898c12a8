"""SIGTERM stops a run like Ctrl-C; stopping never leaves a worker behind or a traceback storm.

Each test sends a real signal to a real run (MuJoCo, NEAT; the pool evaluator where workers
matter) and compares the resumed files with an uninterrupted run's.
"""
import json
import os
import signal
import time

import psutil
import pytest

from tests.conftest import run_cli
from tests.reliability.test_resume import history, start, wait_for_generation

pytestmark = pytest.mark.slow  # each test here starts the CLI or a real run

POOL = ["evaluator=pool", "evaluator.workers=2", "learner.population=12", "seed=6", "record=false"]


def stderr_lines(err: str) -> list[str]:
    return [line for line in err.splitlines() if line.strip()]


def pool_workers(pid: int) -> list[psutil.Process]:
    try:
        children = psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []
    return [c for c in children if "spawn_main" in " ".join(_cmdline(c))]


def _cmdline(proc: psutil.Process) -> list[str]:
    try:
        return proc.cmdline()
    except psutil.Error:
        return []


def gone(procs: list[psutil.Process], within: float) -> bool:
    _, alive = psutil.wait_procs(procs, timeout=within)
    return not alive


def test_sigterm_mid_generation_saves_the_last_generation_and_resume_equals_a_straight_run(tmp_path):
    args = [*POOL, "generations=30"]
    straight = tmp_path / "straight"
    assert run_cli(*args, f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    run = tmp_path / "run"
    proc = start([*args, f"hydra.run.dir={run}"], tmp_path)
    wait_for_generation(proc, 2)  # printed after generation 2's checkpoint: generation 3 is running
    workers = pool_workers(proc.pid)
    assert workers
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    lines = stderr_lines(err)
    assert len(lines) == 1 and "stopped by SIGTERM" in lines[0] and "run the same command again" in lines[0], err
    saved = json.loads((run / "checkpoint.json").read_text())["generation"]
    assert saved >= 2 and f"generations up to {saved} are saved" in lines[0]
    assert gone(workers, within=10)
    out = run_cli(*args, f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 0 and "resuming" in out.stdout, out.stderr
    assert history(run) == history(straight)
    assert (run / "best.json").read_text() == (straight / "best.json").read_text()


def test_ctrl_c_to_the_process_group_while_workers_start_is_one_line(tmp_path):
    """The terminal sends Ctrl-C to every process: workers still importing must stay silent."""
    run = tmp_path / "run"
    proc = start([*POOL, "generations=3", f"hydra.run.dir={run}"], tmp_path, start_new_session=True)
    deadline = time.monotonic() + 120
    while not pool_workers(proc.pid):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()[1][-2000:]
        time.sleep(0.01)
    workers = pool_workers(proc.pid)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    lines = stderr_lines(err)
    assert len(lines) == 1, err
    assert "interrupted; nothing saved yet" in lines[0] and "Traceback" not in err
    assert gone(workers, within=10)
    assert not (run / "checkpoint.json").exists()


def test_workers_of_a_killed_main_process_exit_at_once_and_silently(tmp_path):
    run = tmp_path / "run"
    proc = start([*POOL, "generations=50", f"hydra.run.dir={run}"], tmp_path)
    wait_for_generation(proc, 1)
    workers = pool_workers(proc.pid)
    assert len(workers) == 2
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    assert gone(workers, within=5)  # even mid-slice: nobody would read the result
    err = proc.stderr.read()  # the workers shared this pipe; it closes when the last one exits
    assert "Traceback" not in err and "Error" not in err, err
