"""``sigmoid``: smooth growth, half grown at generation ``center``, ramp width ``width``.

The logistic curve sigma((g - center) / width) never reaches 0 or 1, so it is rescaled to
be exactly 0 at g = 0 and exactly 1 at g = 2 * center (the window symmetric about the centre)
and clipped outside it::

    stage(g) = clip((sigma((g - c) / w) - sigma(-c / w)) / (sigma(c / w) - sigma(-c / w)), 0, 1)

So stage(0) = 0, stage(center) = 0.5, stage(g) = 1 for g >= 2 * center, and stage rises
monotonically in between. A small ``width`` (relative to ``center``) approaches ``step`` at
``center``; a large one approaches ``linear`` until 2 * center. ``center`` = 0 is the reference.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from morphdev.config import bounded
from morphdev.growth import GrowthSchedule


@dataclass
class SigmoidConfig:
    center: float = bounded(60.0, ge=0.0, help="generation at which the stage is 0.5 (full at 2 * center)")
    width: float = bounded(10.0, gt=0.0, help="logistic scale in generations (about 1/4.4 of the 10-90 % rise)")


def _sigma(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


class SigmoidGrowth(GrowthSchedule):
    """Logistic growth rescaled to [0, 1] on generations 0 .. 2 * center (see the module)."""

    def stage(self, generation: int) -> float:
        c, w = self.config.center, self.config.width
        if c <= 0 or generation >= 2 * c:
            return 1.0
        if generation <= 0:
            return 0.0
        lo, hi = _sigma(-c / w), _sigma(c / w)
        return min(max((_sigma((generation - c) / w) - lo) / (hi - lo), 0.0), 1.0)

    def ends_at(self) -> int:
        return math.ceil(2 * self.config.center)
