"""A behaviour descriptor: how much of the time the feet stand, and how often they step."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from morphdev.config import bounded
from morphdev.descriptor import Descriptor


@dataclass
class StanceRateConfig:
    max_rate: float = bounded(5.0, gt=0.0, help="the top of the step rate's range (touchdowns per foot per second)")


class StanceRate(Descriptor):
    """``stance``: the mean fraction of the feet on the ground (0 to 1); ``step_rate``: the
    touchdowns per foot per second (0 to ``max_rate``). The feet are the links no other link
    hangs from."""

    needs_contacts = True  # the simulator reports every link's ground contact per physics step

    def names(self, body):
        return ["stance", "step_rate"]

    def ranges(self, body):
        return [(0.0, 1.0), (0.0, self.config.max_rate)]

    def describe(self, body, result, episode):
        parents = {link.parent for link in body.links}
        feet = [i for i, link in enumerate(body.links) if link.name not in parents]
        down = result.contacts[:, :, feet]  # [episodes, physics steps, feet]
        touchdowns = (down[:, 1:] & ~down[:, :-1]).sum(axis=(1, 2))
        rate = touchdowns / len(feet) / (episode.physics_steps * episode.physics_dt)
        return np.stack([down.mean(axis=(1, 2)), rate], axis=1)
