"""The Recorder interface: what a run shows a person (trajectories, curves), off the hot path.

A recorder is a plugin for the run: the plugin that provides it registers it when the run's
``record`` group names it (hook ``morphdev_run_start``, then :meth:`Recorder.attach`). It
then gets every generation's row of the history; for the generations it ``wants``, the
best individual of the generation is re-simulated with pose capture
(``Simulator.trajectory``) and the trajectory handed over. The population's evaluation
never captures poses, so recording costs one extra episode per recorded generation.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any

import numpy as np

from .body import Body
from .hookspecs import hookimpl
from .simulator import Trajectory


class Recorder(ABC):
    """Constructed as ``cls(config, run_dir=Path, names=dict)``; ``close()`` finishes the file.

    ``quantity`` is the morphology's growth quantity (:class:`~morphdev.morphology.GrowthQuantity`)
    once :meth:`attach` has set it; None for a recorder used outside a run (a replay).
    """

    def __init__(self, config: Any, run_dir: Path, names: dict[str, str]):
        self.config = config
        self.run_dir = Path(run_dir)
        self.names = names
        self.quantity = None
        self._closed = False

    @abstractmethod
    def wants(self, generation: int, last: bool) -> bool:
        """Whether to capture the best individual's episode of ``generation``."""

    @abstractmethod
    def generation(self, row: dict) -> None:
        """One generation's history row (scalars over generations)."""

    @abstractmethod
    def episode(self, generation: int, body: Body, trajectory: Trajectory) -> None:
        """The best individual's episode of a wanted generation."""

    def close(self) -> None:
        """Flush and close the recording."""

    def attach(self, run) -> None:
        """Record ``run`` (:class:`morphdev.run.Run`) from here on: the rows of the
        generations saved before a resume now, every later generation through the hooks."""
        self.quantity = run.quantity
        for row in run.rows:
            self.generation(row)
        run.register(self)

    @hookimpl
    def morphdev_generation_end(self, record: dict, run) -> None:
        """Scalars every generation; the best individual's episode, re-simulated with poses, when wanted."""
        self.generation(record)
        g, result = record["generation"], run.result
        if result.targets is not None and self.wants(g, run.last):
            best = int(np.argmax(result.fitness))
            body, growth = run.lifetimes.individual(best)
            sim = run.evaluator.local_simulator()
            if growth is None:
                trajectory = sim.trajectory(body, result.targets[best])
            else:  # the individual's own body, growing within the episode
                trajectory = sim.trajectory(run.body, result.targets[best], growth=growth)
            self.episode(g, body, trajectory)

    @hookimpl
    def morphdev_run_end(self) -> None:
        if not self._closed:
            self._closed = True
            self.close()
