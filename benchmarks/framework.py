"""The framework's side: episodes/s of ``Evaluator.evaluate`` for each evaluator.

``evaluate`` is what the generation loop calls: control generation from the candidates
(in the main process), the evaluator's simulation, fitness. The controllers are seeded
random smooth functions of the episode inputs, one per episode, so gaits (and contact
counts, which set an episode's cost) differ across the population.
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np
import psutil

from morphdev.episode import EpisodeConfig, open_loop_inputs
from morphdev.evaluator import Evaluator, SimulatorSpec
from morphdev.learner import Candidates
from morphdev.plugins import get_registry


class RandomControllers(Candidates):
    """Seeded open-loop controllers: ``sigmoid(W_p @ inputs)``, a different gait each."""

    def __init__(self, n: int, n_outputs: int, seed: int = 0):
        self.w = np.random.default_rng(seed).normal(0.0, 2.0, (n, n_outputs, 2))

    @property
    def size(self) -> int:
        return len(self.w)

    def outputs(self, inputs: np.ndarray) -> np.ndarray:
        return 1.0 / (1.0 + np.exp(-np.einsum("pai,ki->pka", self.w, inputs)))


def targets_of(body, candidates: Candidates, episode: EpisodeConfig) -> np.ndarray:
    """The joint targets [P, K, A] the framework will simulate (for the raw loops)."""
    return body.targets_from_unit(candidates.outputs(open_loop_inputs(episode)))


def evaluators(engine: str, ray: bool) -> list[tuple[str, dict, int]]:
    """(evaluator name, config, cores used) to measure on ``engine``."""
    from morphdev_plugins.evaluators.auto import native_batch

    out = [("serial", {}, 1)]
    if native_batch(engine):
        out += [("batched", {"workers": 1}, 1), ("batched", {"workers": 2}, 2)]
    out += [("pool", {"workers": 1}, 1), ("pool", {"workers": 2}, 2)]
    if ray:
        out += [("ray", {"workers": 2}, 2)]
    return out


def build(name: str, config: dict, engine: str, episode: EpisodeConfig) -> Evaluator:
    spec = SimulatorSpec(engine, {}, dataclasses.asdict(episode))
    return get_registry().build("evaluator", name, config, prefix="evaluator", spec=spec)


def label(name: str, config: dict) -> str:
    return f"{name} x{config['workers']}" if "workers" in config else name


def time_evaluate(ev: Evaluator, body, candidates: Candidates) -> tuple[float, np.ndarray]:
    """Seconds for one ``evaluate`` of the whole population, and its fitness."""
    t0 = time.perf_counter()
    fitness = ev.evaluate(body, candidates).fitness
    return time.perf_counter() - t0, fitness


def rss_mb(ev: Evaluator | None = None) -> tuple[float, float]:
    """(this process's RSS, the evaluator's worker processes' total RSS) in MB."""
    main = psutil.Process().memory_info().rss / 2**20
    workers = 0.0
    for pid in (getattr(ev, "worker_pids", lambda: [])() if ev is not None else []):
        try:
            workers += psutil.Process(pid).memory_info().rss / 2**20
        except (psutil.NoSuchProcess, TypeError, ValueError):
            pass
    return main, workers
