"""``step``: the final morphology all at once, at generation ``at``."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import bounded
from morphdev.growth import GrowthSchedule


@dataclass
class StepConfig:
    at: int = bounded(60, ge=0, help="generation from which the body is fully grown (stage 0 before it)")


class StepGrowth(GrowthSchedule):
    """stage(g) = 0 for g < at, 1 from g = at on; ``at`` = 0 is the reference."""

    def stage(self, generation: int) -> float:
        return 1.0 if generation >= self.config.at else 0.0

    def ends_at(self) -> int:
        return self.config.at
