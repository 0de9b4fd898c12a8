"""The Recorder interface: what a run shows a person (trajectories, curves), off the hot path.

The generation loop gives a recorder every generation's row of the history; for the
generations it ``wants``, the loop re-simulates only the generation's best individual with
pose capture (``Simulator.trajectory``) and hands over that trajectory. The population's
evaluation never captures poses, so recording costs one extra episode per recorded
generation.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any

from .body import Body
from .simulator import Trajectory


class Recorder(ABC):
    """Constructed as ``cls(config, run_dir=Path, names=dict)``; ``close()`` finishes the file."""

    def __init__(self, config: Any, run_dir: Path, names: dict[str, str]):
        self.config = config
        self.run_dir = Path(run_dir)
        self.names = names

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
