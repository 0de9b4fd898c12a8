"""Where a generation's wall time goes, in the real generation loop (``run_experiment``).

The run is the default one (``python -m morphdev``: quadruped, NEAT population 50, MuJoCo,
the default evaluator) cut to a few generations. The learner and evaluator are the real
ones, wrapped by timing shims registered under their own names, so the loop, the run
directory, history and checkpoints are all exactly the CLI's.
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from morphdev import hookimpl
from morphdev.experiment import plan, run_experiment
from morphdev.plugins import get_plugin_manager, get_registry


def _timed(obj, method: str, clock: dict, key: str) -> None:
    """Wrap ``obj.method`` to append each call's seconds to ``clock[key]``."""
    inner = getattr(obj, method)

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return inner(*args, **kwargs)
        finally:
            clock.setdefault(key, []).append(time.perf_counter() - t0)

    setattr(obj, method, wrapper)  # an instance attribute: the class's callers find it


class _GenerationEnds:
    """A plugin on the ``morphdev_generation_end`` hook: when each generation finished."""

    def __init__(self, clock: dict):
        self.clock = clock

    @hookimpl
    def morphdev_generation_end(self, generation, record, run_dir):
        self.clock.setdefault("ends", []).append(time.perf_counter())


def _register_timed(evaluator: str, learner: str, clock: dict) -> tuple[str, str]:
    reg = get_registry()
    ev_entry, le_entry = reg.entry("evaluator", evaluator), reg.entry("learner", learner)

    def timed_evaluator(config, spec):
        ev = ev_entry.factory(config, spec=spec)
        clock["chosen"] = getattr(ev, "chosen", evaluator)
        _timed(ev, "evaluate", clock, "evaluate")
        _timed(ev, "simulate", clock, "simulate")
        return ev

    def timed_learner(config, **kwargs):
        learner = le_entry.factory(config, **kwargs)
        _timed(learner, "ask", clock, "ask")
        _timed(learner, "tell", clock, "tell")
        return learner

    timed_learner.library_version = le_entry.factory.library_version
    reg.add("evaluator", "bench-timed", timed_evaluator, config=ev_entry.config)
    reg.add("learner", "bench-timed", timed_learner, config=le_entry.config)
    return "bench-timed", "bench-timed"


def compose(overrides: list[str]):
    from hydra import compose as hydra_compose
    from hydra import initialize_config_module

    from morphdev.plugins import use_plugin_configs

    use_plugin_configs()  # the plugins' schemas and option files, as the CLI sees them
    with initialize_config_module(config_module="morphdev_conf", version_base="1.3"):
        return hydra_compose(config_name="config", overrides=overrides)


def run_with(p, plugin) -> tuple[dict, float]:
    """Run plan ``p`` in a temporary directory with ``plugin`` registered on the run's hooks;
    its summary and the seconds ``run_experiment`` took (set-up included)."""
    pm = get_plugin_manager()
    pm.register(plugin, name=f"bench-{type(plugin).__name__}")
    try:
        with tempfile.TemporaryDirectory(prefix="morphdev-bench-") as tmp:
            t0 = time.perf_counter()
            summary = run_experiment(p, Path(tmp) / "run")
            return summary, time.perf_counter() - t0
    finally:
        pm.unregister(plugin)


def breakdown(generations: int, overrides: list[str] | None = None) -> dict:
    """Run the default experiment for ``generations``; where each generation's time went.

    The first generation carries one-off costs (worker start, model compile, the recorder's
    import); the shares are those of the steady generations after it.
    """
    cfg = compose([f"generations={generations}", "progress=false", *(overrides or [])])
    p = plan(cfg)
    clock: dict = {}
    names = _register_timed(p.names["evaluator"], p.names["learner"], clock)
    p.names["evaluator"], p.names["learner"] = names
    summary, total = run_with(p, _GenerationEnds(clock))
    loop = summary["wall_s"]
    # Generations 1.. (steady state): from one generation's end to the next one's.
    steady = slice(1, None) if generations > 1 else slice(None)
    sim = np.array(clock["simulate"])[steady]
    evaluate = np.array(clock["evaluate"])[steady]
    learner = (np.array(clock["ask"]) + np.array(clock["tell"]))[steady]
    wall = np.diff(clock["ends"]) if generations > 1 else np.array([loop])
    parts = {
        "simulation": sim.sum(),
        "control generation + fitness": (evaluate - sim).sum(),
        "learner ask + tell": learner.sum(),
        "bookkeeping (history, checkpoint, best, recording)": wall.sum() - evaluate.sum() - learner.sum(),
    }
    first = loop - wall.sum() if generations > 1 else 0.0
    return {
        "generations": generations, "steady": len(wall), "population": p.configs["learner"].population,
        "evaluator": f"{cfg.evaluator.name} -> {clock.get('chosen')}", "sim": p.names["sim"],
        "loop_s": loop, "setup_s": total - loop, "first_generation_s": first,
        "first_extra_s": first - float(np.median(wall)), "parts": parts, "wall_s": wall.sum(),
        "outside_share": 1.0 - sim.sum() / wall.sum(), "per_generation_s": float(wall.mean()),
        "sim_per_generation_s": float(sim.mean()), "outside_per_generation_s": float((wall - sim).mean()),
    }
