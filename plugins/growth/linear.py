"""``linear``: the paper's schedule, stage(g) = min(g / until, 1); ``until`` = 0 is the reference."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import bounded
from morphdev.growth import GrowthSchedule


@dataclass
class LinearConfig:
    until: int = bounded(60, ge=0, help="generation at which the body is fully grown (0: reference)")


class LinearGrowth(GrowthSchedule):
    """Linear growth from stage 0 at generation 0 to stage 1 at generation ``until``."""

    def stage(self, generation: int) -> float:
        until = self.config.until
        if until <= 0:
            return 1.0
        return min(generation / until, 1.0)

    def ends_at(self) -> int:
        return self.config.until
