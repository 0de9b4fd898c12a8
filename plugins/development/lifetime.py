"""``lifetime``: development within the lifetime (Kriegman, Cheney and Bongard 2018). Every
individual's growth joints move linearly from ``start`` to ``end`` during each episode."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from morphdev.config import ConfigError, bounded

from .stages import StagedDevelopment


@dataclass
class LifetimeConfig:
    start: list = bounded([0.0], ge=0.0, le=1.0, help="stage of the growth joints at birth: one value, or one per "
                          "growth joint (legged: leg 0.10 m + 0.075 m x stage)")
    end: list = bounded([1.0], ge=0.0, le=1.0, help="stage at the end of the episode: one value, or one per growth joint")

    def check(self, prefix: str) -> None:
        for key in ("start", "end"):
            if not getattr(self, key):
                raise ConfigError(f"{prefix}.{key}=[]: needs one stage, or one per growth joint")


class LifetimeDevelopment(StagedDevelopment):
    """The same lifetime for every individual: ``start`` -> ``end`` over each episode."""

    option = "lifetime"

    def __init__(self, config, morphology, schedule, episode):
        super().__init__(config, morphology, schedule, episode)
        self.start, self.end = (self._per_joint(config.start, "start"), self._per_joint(config.end, "end"))

    def _per_joint(self, values: list, key: str) -> np.ndarray:
        n = len(self.joints)
        if len(values) not in (1, n):
            raise ConfigError(f"development.{key}={list(values)}: needs one stage, or one per growth joint "
                              f"({n}: {', '.join(self.joints)})")
        return np.broadcast_to(np.asarray(values, dtype=float), (n,)).copy()

    def lifetimes(self, generation, size, genes=None):
        # Every individual starts alike: the generation's body is the one they start on.
        stage = self.stage(generation)
        reference = float(np.mean(self.start + stage * (self.end - self.start)))
        return self.staged_lifetimes(generation, np.tile(self.start, (size, 1)), np.tile(self.end, (size, 1)),
                                     reference)
