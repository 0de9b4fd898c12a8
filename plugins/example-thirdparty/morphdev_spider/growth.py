"""The staircase schedule: growth in ``steps`` equal jumps, complete at generation ``until``."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import ConfigError, bounded
from morphdev.growth import GrowthSchedule


@dataclass
class StaircaseConfig:
    until: int = bounded(60, ge=1, help="generation from which the body is fully grown")
    steps: int = bounded(3, ge=1, help="number of equal jumps of the stage up to `until`")

    def check(self, prefix: str) -> None:
        if self.steps > self.until:
            raise ConfigError(f"{prefix}.steps={self.steps}: must be <= {prefix}.until={self.until}")


class StaircaseGrowth(GrowthSchedule):
    """stage(g) = floor(steps * g / until) / steps, clipped to 1.

    With until=60, steps=3: 0 for g < 20, 1/3 for 20 <= g < 40, 2/3 up to 59, 1 from 60.
    """

    def stage(self, generation: int) -> float:
        c = self.config
        if generation >= c.until:
            return 1.0
        return (c.steps * max(int(generation), 0) // c.until) / c.steps  # integer floor: exact jumps

    def ends_at(self) -> int:
        return self.config.until
