"""The Development interface: each individual's body over its lifetime, generation by generation.

A development says, for a generation and its population, what body every individual
lives in and how that body changes during the episode (:class:`Lifetimes`). Three families
of morphological-development studies are special cases of it (docs/development.md):

- the per-generation schedule (``development=schedule``, the paper's): every individual of
  generation g on the same body, the growth schedule's stage s(g), fixed within the episode;
- development within the lifetime (``development=lifetime``): each growth joint moves from
  a start to an end value during every episode;
- evolved development (``development=evolved``): each genome carries its own development
  genes (:attr:`Development.genes`), evolved by the learner with the controller.

The per-generation schedule's stage s(g) (the ``growth`` group) applies to all three: it is
where in its development a body starts its life. A lifetime development from start a to end
b starts at ``a + s (b - a)``, so a schedule that reaches stage 1 removes the lifetime
development over the generations until bodies are born at their end (Bongard 2011);
``growth=constant`` (stage 0 at every generation) leaves it whole.

A development works in *stages* per growth joint, 0 (the morphology's body at stage 0) to
1 (at stage 1): its bounds are the morphology's own (the legged family's legs 0.10 to
0.175 m). :meth:`morphdev.morphology.Morphology.growth_setpoints` turns stages into the
growth joints' setpoints.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .body import Body
from .config import ConfigError
from .episode import EpisodeConfig
from .simulator import GrowthPlan

#: The statistics of each development value in history.csv: ``dev_<value>_<statistic>``.
STATISTICS = ("q25", "median", "q75")


@dataclass
class Lifetimes:
    """A generation's bodies over their lifetimes: what the evaluator simulates.

    Attributes:
        body: The generation's body: its structure, joints, ranges and caps, and (without
            ``growth``) every episode's start state.
        stage: The per-generation schedule's stage s(g) (history.csv's ``stage``).
        quantity_stage: The stage whose growth quantity history.csv reports (the schedule:
            ``stage``; a lifetime development: the population's median start).
        growth: Each individual's start and per-step setpoints of the growth joints
            (:class:`~morphdev.simulator.GrowthPlan`); None: every individual on ``body``,
            fixed within the episode.
        values: Per-individual development values, name -> [P] (history.csv's statistics,
            ``dev_<name>_q25``, ``_median``, ``_q75``); the names are
            :attr:`Development.values`.
    """

    body: Body
    stage: float
    quantity_stage: float
    growth: GrowthPlan | None = None
    values: dict[str, np.ndarray] = field(default_factory=dict)

    def individual(self, index: int) -> tuple[Body, GrowthPlan | None]:
        """Individual ``index``'s body and its one-episode plan (None: it lives on ``body``)."""
        if self.growth is None:
            return self.body, None
        plan = self.growth.part(index, index + 1)
        # The body names the individual's own start state too (a reader's, a recorder's).
        start = dict(zip((j.name for j in self.body.growth_joints), map(float, plan.start[0])))
        return replace(self.body, start_height=float(plan.start_height[0]), setpoints=start), plan


class Development(ABC):
    """Constructed as ``cls(config, morphology=..., schedule=..., episode=...)``.

    ``morphology`` is the run's :class:`~morphdev.morphology.Morphology`, ``schedule`` its
    :class:`~morphdev.growth.GrowthSchedule` (the per-generation stage), ``episode`` the
    :class:`~morphdev.episode.EpisodeConfig`. A development with :attr:`genes` gets each
    individual's genes from the learner, in [0, 1].
    """

    #: Whether bodies change within an episode (the simulator must have ``lifetime_growth``).
    within_lifetime: bool = False

    def __init__(self, config: Any, morphology, schedule, episode: EpisodeConfig):
        self.config = config
        self.morphology = morphology
        self.schedule = schedule
        self.episode = episode

    @property
    def genes(self) -> tuple[str, ...]:
        """The names of the development genes each genome carries (in [0, 1]); () for none."""
        return ()

    @property
    def values(self) -> tuple[str, ...]:
        """The per-individual values :meth:`lifetimes` reports (history.csv's ``dev_`` columns)."""
        return ()

    def stage(self, generation: int) -> float:
        """The per-generation schedule's stage at ``generation``."""
        return float(self.schedule.stage(generation))

    @abstractmethod
    def lifetimes(self, generation: int, size: int, genes: np.ndarray | None = None) -> Lifetimes:
        """The bodies of ``size`` individuals of ``generation``; ``genes`` [size, len(genes)]
        in [0, 1] when :attr:`genes` is not empty."""

    def describe(self, genes: np.ndarray | None) -> dict:
        """One individual's development as plain data for best.json (its genes named, and
        what they mean in the morphology's units); {} for a development without genes."""
        return {}

    def history_columns(self) -> tuple[str, ...]:
        """history.csv's development columns: each value's statistics over the population."""
        return tuple(f"dev_{v}_{s}" for v in self.values for s in STATISTICS)

    def history_values(self, lifetimes: Lifetimes) -> dict[str, float]:
        """The generation's values of :meth:`history_columns`."""
        out = {}
        for name in self.values:
            v = np.asarray(lifetimes.values[name], dtype=float)
            for s, q in zip(STATISTICS, np.percentile(v, [25, 50, 75])):
                out[f"dev_{name}_{s}"] = float(q)
        return out


def ramp(start: np.ndarray, end: np.ndarray, steps: int) -> np.ndarray:
    """Stages moving linearly from ``start`` to ``end`` [..., G] over ``steps`` control steps:
    [..., steps, G], the value held during control step k being ``start + (end - start) (k + 1) / steps``
    (the episode starts at ``start`` and its last step holds ``end``)."""
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    t = (np.arange(1, steps + 1, dtype=float) / steps)[:, None]
    return start[..., None, :] + (end - start)[..., None, :] * t


def plan_from_stages(morphology, body: Body, start: np.ndarray, stages: np.ndarray) -> GrowthPlan:
    """The growth plan of per-joint stages: ``start`` [P, G] at the start of each episode,
    ``stages`` [P, K, G] during each control step; the start height is the morphology's for
    the start stages (:meth:`~morphdev.morphology.Morphology.start_heights`)."""
    n = len(body.growth_joints)
    if np.shape(start)[-1] != n:
        raise ValueError(f"{np.shape(start)[-1]} growth stages per individual for a body with {n} growth joints")
    return GrowthPlan(start=morphology.growth_setpoints(start), setpoints=morphology.growth_setpoints(stages),
                      start_height=morphology.start_heights(start))


def require_growth_joints(morphology, option: str) -> int:
    """The number of growth joints of ``morphology``'s bodies, refusing a lifetime development
    of a body that has none or whose growth changes anything but them (``ConfigError``)."""
    young, adult = morphology.body(0.0), morphology.body(1.0)
    n = len(young.growth_joints)
    if young.structure_key() != adult.structure_key():
        raise ConfigError(f"development={option}: this morphology's growth changes its joints' ranges or caps "
                          "(e.g. morph.grows=range_of_motion or torque), which no backend changes within an "
                          "episode or per individual; use morph.grows=leg_length, or development=schedule")
    if n == 0 or young.growth_setpoints == adult.growth_setpoints:
        raise ConfigError(f"development={option}: this morphology has no growth joint that its stage moves; "
                          "use development=schedule")
    return n
