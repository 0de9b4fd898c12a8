"""Cores for one job: sweep jobs x evaluator workers never exceed the cores given.

A SLURM task's affinity is already its ``cpus_per_task``; but Hydra's joblib launcher runs
``n_jobs`` jobs side by side, each seeing every core, and submitit's local launcher starts
every job at once. For those, each job's evaluator gets its share of the cores.
"""
from __future__ import annotations

import os
import sys
from typing import Any


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity: taskset, SLURM, containers)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # macOS, Windows: no affinity API
        return max(1, os.cpu_count() or 1)


def concurrent_jobs(hydra_cfg: Any) -> int:
    """How many sweep jobs run at once beside this one (1 outside a parallel sweep)."""
    try:
        from hydra.types import RunMode

        if hydra_cfg.mode != RunMode.MULTIRUN:
            return 1
        target = str(hydra_cfg.launcher.get("_target_", ""))
    except Exception:
        return 1
    cores = available_cores()
    if "joblib" in target.lower():
        n_jobs = int(hydra_cfg.launcher.get("n_jobs", -1) or -1)
        return cores if n_jobs < 0 else max(1, min(n_jobs, cores))
    if "LocalLauncher" in target:  # submitit_local: every job at once
        return cores
    return 1


def cap_workers(evaluator_cfg: Any, jobs: int) -> None:
    """Give the evaluator at most cores // jobs workers (0, "all cores", becomes that share)."""
    workers = getattr(evaluator_cfg, "workers", None)
    if workers is None or jobs <= 1:
        return
    share = max(1, available_cores() // jobs)
    if workers == 0 or workers > share:
        if workers > share:
            print(f"morphdev: evaluator.workers={workers} lowered to {share}: {jobs} sweep jobs share "
                  f"{available_cores()} cores", file=sys.stderr)
        evaluator_cfg.workers = share
