"""``evaluator=auto`` (the default): the fastest correct evaluator for the chosen engine.

- an engine with a native batch (``native_batch = True`` on its registered factory or
  class, e.g. MuJoCo's ``mujoco.rollout``): ``batched`` on ``workers`` threads;
- any other engine: ``pool`` with ``workers`` processes;
- one core only: ``batched`` (native) or ``serial``: a pool of one only adds a pipe.

``workers: 0`` means all cores given to this process (``os.sched_getaffinity``). The choice
is made from the registry entry, before any engine is imported.
"""
from __future__ import annotations

from morphdev.evaluator import Evaluator, SimulatorSpec
from morphdev.plugins import get_registry

from .config import AutoConfig, BatchedConfig, PoolConfig, resolve_workers


def native_batch(sim_name: str) -> bool:
    """Whether the simulator registered as ``sim_name`` batches natively (no import needed)."""
    return bool(getattr(get_registry().entry("simulator", sim_name).factory, "native_batch", False))


def choose(config: AutoConfig, sim_name: str) -> tuple[str, object]:
    """The evaluator name and config ``auto`` stands for, for ``sim_name``."""
    workers = resolve_workers(config.workers)
    if native_batch(sim_name):
        return "batched", BatchedConfig(workers=workers)
    if workers <= 1:
        from .serial import SerialConfig

        return "serial", SerialConfig()
    return "pool", PoolConfig(workers=workers, start_method=config.start_method, timeout=config.timeout,
                              start_timeout=config.start_timeout, retries=config.retries)


def auto_evaluator(config: AutoConfig, spec: SimulatorSpec) -> Evaluator:
    """Build the evaluator :func:`choose` picks; its ``chosen`` attribute names it."""
    name, cfg = choose(config, spec.name)
    evaluator = get_registry().entry("evaluator", name).factory(cfg, spec=spec)
    evaluator.chosen = name
    return evaluator
