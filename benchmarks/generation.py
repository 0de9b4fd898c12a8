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

from morphdev.experiment import plan, run_experiment
from morphdev.registry import get_registry


def _timed(obj, method: str, clock: dict, key: str) -> None:
    inner = getattr(obj, method)

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return inner(*args, **kwargs)
        finally:
            clock[key] = clock.get(key, 0.0) + time.perf_counter() - t0

    setattr(obj, method, wrapper)  # an instance attribute: the class's callers find it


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

    with initialize_config_module(config_module="morphdev_conf", version_base="1.3"):
        return hydra_compose(config_name="config", overrides=overrides)


def breakdown(generations: int, overrides: list[str] | None = None) -> dict:
    """Run the default experiment for ``generations``; seconds per part, per generation."""
    cfg = compose([f"generations={generations}", "progress=false", *(overrides or [])])
    p = plan(cfg)
    clock: dict = {}
    names = _register_timed(p.names["evaluator"], p.names["learner"], clock)
    p.names["evaluator"], p.names["learner"] = names
    with tempfile.TemporaryDirectory(prefix="morphdev-bench-") as tmp:
        t0 = time.perf_counter()
        summary = run_experiment(p, Path(tmp) / "run")
        total = time.perf_counter() - t0
    loop = summary["wall_s"]
    sim = clock["simulate"]
    parts = {
        "simulation": sim,
        "control generation + fitness": clock["evaluate"] - sim,
        "learner ask + tell": clock["ask"] + clock["tell"],
        "bookkeeping (history, checkpoint, best)": loop - clock["evaluate"] - clock["ask"] - clock["tell"],
    }
    return {
        "generations": generations, "population": p.configs["learner"].population,
        "evaluator": f"{cfg.evaluator.name} -> {clock.get('chosen')}", "sim": p.names["sim"],
        "morph": cfg.morph.get("legs", "?"), "loop_s": loop, "setup_s": total - loop,
        "parts": parts, "outside_share": 1.0 - sim / loop,
        "per_generation_s": loop / generations,
    }
