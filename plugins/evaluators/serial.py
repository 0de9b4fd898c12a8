"""The serial evaluator: one simulator in the main process, one episode after another."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from morphdev.body import Body
from morphdev.config import bounded
from morphdev.evaluator import Evaluator
from morphdev.simulator import BatchResult, GrowthPlan


@dataclass
class SerialConfig:
    workers: int = bounded(1, ge=1, le=1, help="always 1: serial")


class SerialEvaluator(Evaluator):
    """The reference path every faster evaluator must agree with."""

    def simulate(self, body: Body, targets: np.ndarray, growth: GrowthPlan | None = None) -> BatchResult:
        if growth is not None:
            return self.local_simulator().simulate_batch(body, targets, threads=1, growth=growth)
        return self.local_simulator().simulate_batch(body, targets, threads=1)
