"""The Descriptor interface: what an episode's behaviour was, as a few numbers in known ranges.

A quality-diversity learner (``learner=mapelites``) keeps the best controller it has seen in
every cell of the space its descriptor spans, rather than the best controller alone: how
much of the episode each foot was on the ground, where the robot went. A descriptor is a
plugin of its own kind (``registry.add("descriptor", name, cls, config=...)``), configured
in the learner's section (``learner/descriptor=<option>``, keys ``learner.descriptor.*``).

It reads an episode's raw outcome, :class:`~morphdev.simulator.BatchResult`: the front
point's start and end, and, for a descriptor whose factory says ``needs_contacts = True``,
each link's ground contact after every physics step (:attr:`BatchResult.contacts`; the core
asks the simulator for them, and refuses a simulator that cannot report them).
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from .body import Body
from .episode import EpisodeConfig
from .simulator import BatchResult


class Descriptor(ABC):
    """Behaviour descriptors of a batch of episodes. Constructed as ``cls(config)``.

    :meth:`names` and :meth:`ranges` are asked once, for the body at the run's first stage
    (growth changes lengths, not which links there are); :meth:`describe` once per generation.
    """

    #: Whether :meth:`describe` reads :attr:`BatchResult.contacts` (the simulator then reports them).
    needs_contacts: bool = False

    def __init__(self, config: Any):
        self.config = config

    @abstractmethod
    def names(self, body: Body) -> list[str]:
        """One name per descriptor (the archive's columns, the heatmap's axes)."""

    @abstractmethod
    def ranges(self, body: Body) -> list[tuple[float, float]]:
        """(low, high) of each descriptor, in :meth:`names` order: the archive's bounds
        (values outside are put in the nearest cell)."""

    @abstractmethod
    def describe(self, body: Body, result: BatchResult, episode: EpisodeConfig) -> np.ndarray:
        """The descriptors of every episode of ``result``, [P, len(names)]. An unstable
        episode's may be anything, NaN included: it never enters an archive."""
