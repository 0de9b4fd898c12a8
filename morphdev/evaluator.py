"""The Evaluator interface: runs a generation's episodes on a simulator, returns fitness.

An evaluator is given a :class:`SimulatorSpec` (plain data: the backend's registry name and
its config as a dict, plus the episode config), never a simulator object, so that worker
processes, threads or remote machines can each rebuild their own backend from it.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .body import Body
from .episode import EpisodeConfig, fitness_from, open_loop_inputs, score_falls
from .learner import Candidates
from .simulator import BatchResult, GrowthPlan, Simulator


@dataclass
class SimulatorSpec:
    """How to build a simulator anywhere: registry name, config dict, episode dict, and
    whether its episodes report contacts (:meth:`~morphdev.simulator.Simulator.report_contacts`)."""

    name: str
    config: dict = field(default_factory=dict)
    episode: dict = field(default_factory=dict)
    contacts: bool = False

    def episode_config(self) -> EpisodeConfig:
        """The episode config this spec's simulators run."""
        return EpisodeConfig(**self.episode)

    def build(self) -> Simulator:
        """Build the simulator in this process from the registry (entry points)."""
        from .plugins import get_registry

        sim = get_registry().build("simulator", self.name, self.config, episode=EpisodeConfig(**self.episode))
        if self.contacts:
            sim.report_contacts()
        return sim


@dataclass
class Evaluation:
    """Fitness of a generation, plus which episodes blew up."""

    fitness: np.ndarray
    unstable: np.ndarray
    raw: BatchResult | None = None
    # The joint targets that were simulated [P, K, A] (open loop only): recordings replay them.
    targets: np.ndarray | None = None
    # Which episodes fell (episode.fall other than none; morphdev.episode.score_falls), else None.
    fallen: np.ndarray | None = None


class Evaluator(ABC):
    """Constructed as ``cls(config, spec)``; ``close()`` releases workers."""

    def __init__(self, config: Any, spec: SimulatorSpec):
        self.config = config
        self.spec = spec
        self.episode = EpisodeConfig(**spec.episode)
        self.inputs = open_loop_inputs(self.episode)

    def evaluate(self, body: Body, candidates: Candidates, growth: GrowthPlan | None = None) -> Evaluation:
        """Fitness of every candidate on ``body``; ``growth``: each candidate's own growth
        over its lifetime (:class:`~morphdev.simulator.GrowthPlan`, one episode per candidate).

        Open-loop candidates: the whole population's targets are computed here, in the
        calling process, and handed to :meth:`simulate` as one array.
        """
        targets = None
        if growth is not None and growth.size != candidates.size:
            raise ValueError(f"a growth plan of {growth.size} episodes for {candidates.size} candidates")
        if candidates.open_loop:
            targets = body.targets_from_unit(candidates.outputs(self.inputs))
            raw = self.simulate(body, targets) if growth is None else self.simulate(body, targets, growth=growth)
        else:
            raw = self.simulate_closed_loop(body, candidates, growth)
        fitness, unstable = fitness_from(
            raw.front_start, raw.front_end, raw.unstable, self.episode, body.front_x0)
        fallen = None
        if self.episode.fall != "none":
            fitness, fallen = score_falls(fitness, unstable, raw, body, self.episode)
        return Evaluation(fitness=fitness, unstable=unstable, raw=raw, targets=targets, fallen=fallen)

    @abstractmethod
    def simulate(self, body: Body, targets: np.ndarray, growth: GrowthPlan | None = None) -> BatchResult:
        """Episodes for joint targets [P, control_steps, controls]; ``growth`` (given only
        when there is one) each episode's own growth plan, for the simulator's
        ``simulate_batch(..., growth=)``."""

    def simulate_closed_loop(self, body: Body, candidates: Candidates, growth: GrowthPlan | None = None) -> BatchResult:
        """Closed-loop episodes, one at a time in this process (the correct, slow path)."""
        sim = self.local_simulator()
        lo, hi = body.control_ranges()
        parts = []
        for i in range(candidates.size):
            policy = candidates.policy(i)

            def targets(k: int, obs: np.ndarray, policy=policy) -> np.ndarray:
                x = np.concatenate([self.inputs[k], obs])
                return lo + np.clip(policy(x), 0.0, 1.0) * (hi - lo)

            if growth is None:
                parts.append(sim.simulate_policy(body, targets))
            else:
                parts.append(sim.simulate_policy(body, targets, growth=growth.part(i, i + 1)))
        return concat_results(parts)

    def local_simulator(self) -> Simulator:
        """A simulator in this process, built once."""
        if getattr(self, "_local", None) is None:
            self._local = self.spec.build()
        return self._local

    def close(self) -> None:
        if getattr(self, "_local", None) is not None:
            self._local.close()
            self._local = None


def concat_results(parts: list[BatchResult]) -> BatchResult:
    """Join batch results in order (their contacts and root paths too, when every part has them)."""
    contacts = [p.contacts for p in parts]
    roots = [p.root_path for p in parts]
    return BatchResult(
        front_start=np.concatenate([p.front_start for p in parts]),
        front_end=np.concatenate([p.front_end for p in parts]),
        unstable=np.concatenate([p.unstable for p in parts]),
        contacts=np.concatenate(contacts) if parts and all(c is not None for c in contacts) else None,
        root_path=np.concatenate(roots) if parts and all(r is not None for r in roots) else None,
    )
