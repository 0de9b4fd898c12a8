"""``onset``: no growth until generation ``start``, linear growth up to generation ``until``."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import ConfigError, bounded
from morphdev.growth import GrowthSchedule


@dataclass
class OnsetConfig:
    start: int = bounded(20, ge=0, help="last generation at stage 0 (growth begins after it)")
    until: int = bounded(80, ge=1, help="generation at which the body is fully grown (> start)")

    def check(self, prefix: str) -> None:
        if self.start >= self.until:
            raise ConfigError(f"{prefix}.start={self.start}: must be < {prefix}.until={self.until}")


class OnsetGrowth(GrowthSchedule):
    """stage(g) = clip((g - start) / (until - start), 0, 1).

    ``start`` = 0 is the paper's ``linear`` schedule with the same ``until``.
    """

    def stage(self, generation: int) -> float:
        c = self.config
        return min(max((generation - c.start) / (c.until - c.start), 0.0), 1.0)

    def ends_at(self) -> int:
        return self.config.until
