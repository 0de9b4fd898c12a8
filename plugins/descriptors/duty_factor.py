"""``duty_factor``: the fraction of the episode each foot touches the ground."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from morphdev.body import Body
from morphdev.config import ConfigError, bounded
from morphdev.descriptor import Descriptor
from morphdev.episode import EpisodeConfig
from morphdev.simulator import BatchResult


@dataclass
class DutyFactorConfig:
    """Duty factors: one descriptor per foot, in [0, 1]."""

    feet: list[str] = bounded([], help="the feet's link names; []: every link no other link hangs from, in link order")


def feet(body: Body, names: list[str]) -> list[int]:
    """Indices (``body.links`` order) of the feet: ``names``, or the links without children."""
    links = [link.name for link in body.links]
    if not names:
        parents = {link.parent for link in body.links}
        return [i for i, name in enumerate(links) if name not in parents]
    unknown = [n for n in names if n not in links]
    if unknown:
        raise ConfigError(f"learner.descriptor.feet={names}: {', '.join(unknown)} not a link of {body.name}; "
                          f"its links: {', '.join(links)}")
    return [links.index(n) for n in names]


class DutyFactor(Descriptor):
    """The fraction of the episode each foot is on the ground.

    Each foot's descriptor is the fraction of the control steps' physics steps after which it
    touched the ground (0: always in the air, 1: never lifted)."""

    needs_contacts = True

    def names(self, body: Body) -> list[str]:
        return [f"duty_{body.links[i].name}" for i in feet(body, self.config.feet)]

    def ranges(self, body: Body) -> list[tuple[float, float]]:
        return [(0.0, 1.0)] * len(feet(body, self.config.feet))

    def describe(self, body: Body, result: BatchResult, episode: EpisodeConfig) -> np.ndarray:
        if result.contacts is None:
            raise RuntimeError("duty_factor: the simulator reported no contacts")
        return result.contacts[:, :, feet(body, self.config.feet)].mean(axis=1)
