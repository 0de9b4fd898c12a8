"""Cores for one job: sweep jobs x evaluator workers never exceed the cores given.

A SLURM task's affinity is already its ``cpus_per_task``; but Hydra's joblib launcher runs
``n_jobs`` jobs side by side, each seeing every core, and submitit's local launcher starts
every job at once. For those, each job's evaluator gets its share of the cores.

Workers asked beyond that share, or beyond the population, are capped with one line on
stderr before anything starts, not refused: the episodes are independent and each is
simulated alike wherever it runs, so the count changes the speed, never the results, and a
command line written for a large node still runs on a laptop. Past the cores, workers only
add processes and memory (``workers=1000`` on two cores would start hundreds of engines).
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


def cap_workers(evaluator_cfg: Any, jobs: int = 1, population: int | None = None) -> None:
    """Bound ``evaluator_cfg.workers`` (in place) to this job's cores and to ``population``.

    This job's cores are :func:`available_cores` shared among ``jobs`` sweep jobs running at
    once. A count above the bound is lowered, with one line on stderr saying why; ``0``
    ("all cores") becomes the bound silently where that is fewer than all cores. An
    evaluator whose workers run elsewhere (a Ray cluster's ``address``) is bounded by the
    population only.
    """
    workers = getattr(evaluator_cfg, "workers", None)
    if workers is None:
        return
    cores = available_cores()
    share = max(1, cores // max(1, jobs))
    remote = bool(getattr(evaluator_cfg, "address", ""))
    bounds = [b for b in (None if remote else share, population) if b]
    if not bounds:
        return
    bound = min(bounds)
    if workers == 0:
        if bound < cores:
            evaluator_cfg.workers = bound
        return
    if workers <= bound:
        return
    if population and bound == population and (remote or population < share):
        why = f"a population of {population} keeps at most {population} busy"
    elif jobs > 1:
        why = f"{jobs} sweep jobs share {cores} cores"
    else:
        why = f"this process may run on {cores} cores; more only add processes and memory, results are the same"
    print(f"morphdev: evaluator.workers={workers} lowered to {bound}: {why}", file=sys.stderr, flush=True)
    evaluator_cfg.workers = bound
