"""``constant``: the same stage at every generation (``stage``, default 0).

With ``development=schedule`` a body that never develops (stage 0: the short-legged
control; stage 1 is ``growth=none``); with a lifetime development (``development=lifetime``
or ``evolved``), stage 0 leaves every lifetime's start where it is, over all generations.
"""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import bounded
from morphdev.growth import GrowthSchedule


@dataclass
class ConstantConfig:
    stage: float = bounded(0.0, ge=0.0, le=1.0, help="the stage at every generation")


class ConstantGrowth(GrowthSchedule):
    """stage(g) = ``stage`` for every g."""

    def stage(self, generation: int) -> float:
        return float(self.config.stage)
