"""The GrowthSchedule interface: how grown the body is at each generation."""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any


class GrowthSchedule(ABC):
    """Constructed as ``cls(config)``; maps a generation (0-based) to a stage in [0, 1]."""

    def __init__(self, config: Any):
        self.config = config

    @abstractmethod
    def stage(self, generation: int) -> float:
        """Stage in [0, 1] at ``generation``; 1 means the final morphology."""

    def ends_at(self) -> int:
        """The first generation from which the stage stays 1 (0 for no growth)."""
        return 0
