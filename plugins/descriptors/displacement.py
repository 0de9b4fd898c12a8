"""``displacement``: where the robot went, as the direction and length of its displacement."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from morphdev.body import Body
from morphdev.config import bounded
from morphdev.descriptor import Descriptor
from morphdev.episode import EpisodeConfig
from morphdev.simulator import BatchResult


@dataclass
class DisplacementConfig:
    """The front point's horizontal displacement over the episode, in polar coordinates."""

    max_length: float = bounded(1.0, gt=0.0, help="the top of the length's range (m); longer ones share its last cells")


class Displacement(Descriptor):
    """Where the robot went: the direction and length of the front point's displacement.

    ``direction``: the angle of the horizontal displacement from +x (rad, -pi to pi,
    counter-clockwise); ``length``: its length (m, 0 to ``max_length``)."""

    def names(self, body: Body) -> list[str]:
        return ["direction", "length"]

    def ranges(self, body: Body) -> list[tuple[float, float]]:
        return [(-math.pi, math.pi), (0.0, float(self.config.max_length))]

    def describe(self, body: Body, result: BatchResult, episode: EpisodeConfig) -> np.ndarray:
        delta = np.asarray(result.front_end, dtype=float) - np.asarray(result.front_start, dtype=float)
        return np.stack([np.arctan2(delta[:, 1], delta[:, 0]), np.hypot(delta[:, 0], delta[:, 1])], axis=1)
