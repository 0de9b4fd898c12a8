"""``evaluator=batched``: the whole population in one native multi-threaded engine call.

The control arrays are computed in the main process (:meth:`Evaluator.evaluate`) and the
backend's ``simulate_batch(body, targets, threads=N)`` runs every episode, on MuJoCo through
``mujoco.rollout``'s C++ thread pool. Closed-loop candidates take the base class's correct
step-wise path. On an engine without a native batch (``native_batch = False``) the call
still works but runs on one core; a warning says to use ``evaluator=pool``.
"""
from __future__ import annotations

import warnings

import numpy as np

from morphdev.body import Body
from morphdev.evaluator import Evaluator, SimulatorSpec
from morphdev.simulator import BatchResult, GrowthPlan

from .config import BatchedConfig, resolve_workers


class BatchedEvaluator(Evaluator):
    """One simulator in this process; its native batch runs on ``workers`` threads."""

    def __init__(self, config: BatchedConfig, spec: SimulatorSpec):
        super().__init__(config, spec)
        self.threads = resolve_workers(config.workers)
        self._warned = False

    def simulate(self, body: Body, targets: np.ndarray, growth: GrowthPlan | None = None) -> BatchResult:
        sim = self.local_simulator()
        if not sim.native_batch and self.threads > 1 and not self._warned:
            warnings.warn(
                f"evaluator=batched: sim={self.spec.name} has no native batch, so its episodes run "
                f"on one core; evaluator=pool uses {self.threads}", stacklevel=2)
            self._warned = True
        if growth is not None:
            return sim.simulate_batch(body, targets, threads=self.threads, growth=growth)
        return sim.simulate_batch(body, targets, threads=self.threads)
