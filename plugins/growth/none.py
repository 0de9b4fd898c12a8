"""``none``: the reference, the final morphology from generation 0 (the paper's G = 0)."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import bounded
from morphdev.growth import GrowthSchedule


@dataclass
class NoGrowthConfig:
    """The reference: the final morphology from generation 0. ``until`` is always 0."""

    until: int = bounded(0, ge=0, le=0, help="always 0: no development")


class NoGrowth(GrowthSchedule):
    def stage(self, generation: int) -> float:
        return 1.0
