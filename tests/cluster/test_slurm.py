"""``hydra/launcher=slurm`` on a real SLURM queue (tests/cluster/slurm_up.sh): a sweep runs as
SLURM array tasks and is analyzed; a job preempted by the scheduler requeues and resumes to
the history of a run that was never stopped.
"""
from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path

from tests.conftest import run_cli
from tests.reliability.test_resume import history
from tests.test_sweeps import sweep_and_analyze

# 1 GB: these runs need a few hundred MB, and a small request never waits for memory.
SLURM = ["hydra/launcher=slurm", "hydra.launcher.mem_gb=1"]
PREEMPTED = ["generations=12", "learner.population=12", "seed=6", "record=false"]


def scontrol(*args: str) -> str:
    return subprocess.run(["scontrol", *args], capture_output=True, text=True, timeout=60).stdout


def job_ids(sweep: Path) -> list[str]:
    """The SLURM ids of a sweep's jobs (submitit names a job's folder by its id)."""
    return sorted(p.name for p in (sweep / ".submitit").iterdir() if re.fullmatch(r"\d+(_\d+)?", p.name)
                  and any(p.glob("*_log.out")))


def rows(path: Path) -> int:
    try:
        return len(path.read_text().splitlines()) - 1
    except FileNotFoundError:
        return 0


def test_a_sweep_runs_as_slurm_jobs_and_is_analyzed(tmp_path, slurm):
    sweep = sweep_and_analyze(tmp_path, "slurm", *SLURM)  # 4 runs, analyzed: see tests/test_sweeps.py
    ids = job_ids(sweep)
    assert len(ids) == 4
    for job in ids:  # each run was a job of this queue, on its one node, and completed there
        info = scontrol("show", "job", "--oneliner", job)
        assert "JobState=COMPLETED" in info and "NodeList=localhost" in info and "Partition=debug" in info, info
        assert "NumCPUs=1 " in info and "JobName=morphdev " in info  # conf/hydra/launcher/slurm.yaml


def test_a_preempted_job_requeues_and_resumes_to_the_same_history(tmp_path, slurm):
    straight = tmp_path / "straight"
    assert run_cli(*PREEMPTED, f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    sweep = tmp_path / "sweep"
    launcher = subprocess.Popen([sys.executable, "-m", "morphdev", "-m", *SLURM, *PREEMPTED, f"hydra.sweep.dir={sweep}"],
                                cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    job = None
    try:
        deadline = time.monotonic() + 180
        while rows(sweep / "0" / "history.csv") < 3:  # generation 3 is running now
            assert launcher.poll() is None and time.monotonic() < deadline, launcher.communicate()[1][-3000:]
            time.sleep(0.02)
        [job] = job_ids(sweep)
        # What SLURM sends a job it preempts (submitit's own test does the same): SIGTERM,
        # then the job's --signal (USR2), on which submitit requeues it.
        for sig in ("TERM", "USR2"):
            subprocess.run(["scancel", f"--signal={sig}", job], check=True, timeout=60)
        _, err = launcher.communicate(timeout=300)
    finally:
        if launcher.poll() is None:
            launcher.kill()
            launcher.communicate()
        if job is not None and "JobState=COMPLETED" not in scontrol("show", "job", job):
            subprocess.run(["scancel", job], timeout=60)
    assert launcher.returncode == 0, err[-3000:]
    log = "".join(p.read_text() for p in (sweep / ".submitit").rglob("*_log.out"))
    assert "this job is preempted" in log and "Requeued job" in log
    assert "morphdev: resuming" in log  # the second start continued, it did not start over
    info = scontrol("show", "job", "--oneliner", job)
    assert "Restarts=1" in info and "JobState=COMPLETED" in info, info  # SLURM ran it twice
    assert history(sweep / "0") == history(straight)
    assert (sweep / "0" / "best.json").read_text() == (straight / "best.json").read_text()
