"""``schedule``: the paper's development. Every individual of generation g lives on the
morphology's body at the growth schedule's stage s(g), fixed within the episode."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from morphdev.development import Development, Lifetimes


@dataclass
class ScheduleConfig:
    """No settings: the growth schedule (the ``growth`` group) says everything."""


class ScheduleDevelopment(Development):
    """One body per generation: ``morphology.body(schedule.stage(g))``."""

    def lifetimes(self, generation: int, size: int, genes: np.ndarray | None = None) -> Lifetimes:
        stage = self.stage(generation)
        return Lifetimes(body=self.morphology.body(stage), stage=stage, quantity_stage=stage)
