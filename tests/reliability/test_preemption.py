"""A sweep job preempted under hydra/launcher=submitit_local requeues and continues.

submitit signals a job it is about to stop with SIGUSR2 (SLURM does so ``signal_delay_s``
before the time limit or at preemption); its handler calls the launcher's ``checkpoint()``
and requeues the job, which submitit_local runs again in the same job directory, where the
run resumes from checkpoint.json. Here the signal is real, sent to the job's process
mid-generation.
"""
import signal
import subprocess
import sys
import time

import psutil
import pytest

from tests.conftest import run_cli
from tests.reliability.test_resume import history

pytestmark = pytest.mark.slow  # each test here starts the CLI or a real run

ARGS = ["generations=10", "learner.population=12", "seed=6", "record=false"]


def job_process(launcher: subprocess.Popen) -> psutil.Process | None:
    for child in psutil.Process(launcher.pid).children(recursive=True):
        try:
            if "submitit.core._submit" in " ".join(child.cmdline()):
                return child
        except psutil.Error:
            pass
    return None


def rows(path) -> int:
    try:
        return len(path.read_text().splitlines()) - 1
    except FileNotFoundError:
        return 0


def test_preempted_submitit_job_requeues_and_its_history_equals_a_straight_run(tmp_path):
    straight = tmp_path / "straight"
    assert run_cli(*ARGS, f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    sweep = tmp_path / "sweep"
    launcher = subprocess.Popen(
        [sys.executable, "-m", "morphdev", "-m", "hydra/launcher=submitit_local", *ARGS, f"hydra.sweep.dir={sweep}"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while rows(sweep / "0" / "history.csv") < 3:  # generation 3 is running now
        assert launcher.poll() is None and time.monotonic() < deadline, launcher.communicate()[1][-2000:]
        time.sleep(0.01)
    job = job_process(launcher)
    assert job is not None
    job.send_signal(signal.SIGUSR2)
    _, err = launcher.communicate(timeout=240)
    assert launcher.returncode == 0, err[-3000:]
    log = "".join(p.read_text() for p in (sweep / ".submitit").rglob("*_log.out"))
    assert "this job is preempted" in log and "Requeued job" in log
    assert "morphdev: resuming" in log  # the second start continued, it did not start over
    assert history(sweep / "0") == history(straight)
    assert (sweep / "0" / "best.json").read_text() == (straight / "best.json").read_text()
