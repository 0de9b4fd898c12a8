"""The evaluators' settings (``evaluator=...``) and how many cores "all" means; no engine.

``workers: 0`` means every core this process may run on (``os.sched_getaffinity``), which
is what a cluster scheduler or ``taskset`` gives it, not the machine's total.
"""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import bounded
from morphdev.cores import available_cores

START_METHODS = ("spawn", "forkserver")


def resolve_workers(workers: int) -> int:
    """``workers`` as a count: 0 means :func:`available_cores`."""
    return available_cores() if workers <= 0 else int(workers)


@dataclass
class BatchedConfig:
    """``evaluator=batched``: one native multi-threaded call per generation."""

    workers: int = bounded(0, ge=0, help="native threads; 0: all cores of this process")


@dataclass
class PoolConfig:
    """``evaluator=pool``: persistent worker processes, each given chunks of episodes when free."""

    workers: int = bounded(0, ge=0, help="worker processes; 0: all cores of this process")
    start_method: str = bounded("spawn", choices=START_METHODS, help="multiprocessing context (never fork)")
    timeout: float = bounded(600.0, gt=0.0, help="seconds a worker may take for its slice")
    start_timeout: float = bounded(180.0, gt=0.0, help="seconds a worker may take to start")
    retries: int = bounded(1, ge=0, le=5, help="restarts of a dead worker before failing")


@dataclass
class RayConfig:
    """``evaluator=ray``: one actor (one simulator) per worker on a Ray cluster."""

    workers: int = bounded(0, ge=0, help="actors; 0: all cores (local) or the cluster's CPUs")
    address: str = bounded("", help="'' starts a local Ray; 'auto' or ray://host:port joins a cluster")
    timeout: float = bounded(600.0, gt=0.0, help="seconds an actor may take for its slice")
    start_timeout: float = bounded(180.0, gt=0.0, help="seconds Ray and the actors may take to start")
    retries: int = bounded(1, ge=0, le=5, help="restarts of a dead actor before failing")


@dataclass
class AutoConfig:
    """``evaluator=auto``: batched for native-batch engines, else pool (serial on 1 core)."""

    workers: int = bounded(0, ge=0, help="threads or processes; 0: all cores of this process")
    start_method: str = bounded("spawn", choices=START_METHODS, help="for the pool (never fork)")
    timeout: float = bounded(600.0, gt=0.0, help="seconds a worker may take for its slice (pool)")
    start_timeout: float = bounded(180.0, gt=0.0, help="seconds a worker may take to start (pool)")
    retries: int = bounded(1, ge=0, le=5, help="restarts of a dead worker before failing (pool)")
