"""The Simulator interface: a backend turns a body and control sequences into episodes.

The interface is batch-shaped (like revolve2's ``simulate_batch``): the open-loop fast path
hands a backend only numbers, a body and an array of joint targets
``[population, control_steps, controls]``. A closed-loop controller goes through
``simulate_policy``, one episode at a time.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np

from .body import Body
from .episode import EpisodeConfig


@dataclass
class BatchResult:
    """Raw outcome of a batch of episodes: the front point at start and end, [P, 3] each.

    ``unstable`` marks episodes whose physics blew up (NaN state); the core turns all of it
    into fitness with :func:`morphdev.episode.fitness_from`, so every backend scores alike.

    ``contacts`` [P, S, L] (bool), only from a simulator asked to report them
    (:meth:`Simulator.report_contacts`), else None: whether link ``l`` (``body.links``
    order) touched the ground after physics step ``s`` of the control steps (S =
    ``episode.physics_steps``, the preroll's steps not included). An episode that blew up
    has no contacts from the step it stopped at.
    ``root_path`` [P, control_steps + 1, 7]: the root link's frame (as :mod:`morphdev.body`
    defines it: at the start ``(0, 0, start_height)``, unrotated) as position and (w, x, y, z)
    orientation at the start pose and after each control step; NaN after a blow-up. A
    backend that declares :attr:`Simulator.reports_root_path` fills it in when its episode
    asks for it (``episode.fall`` other than ``none``, :func:`morphdev.episode.score_falls`);
    otherwise None.
    """

    front_start: np.ndarray
    front_end: np.ndarray
    unstable: np.ndarray
    contacts: np.ndarray | None = None
    root_path: np.ndarray | None = None


@dataclass
class Trajectory:
    """Poses of every link at each control step, for recordings (engine-neutral).

    ``positions[t, l]`` is the world position of link ``l``'s box centre, ``quaternions[t, l]``
    its orientation as (w, x, y, z); ``front[t]`` the front point. ``t = 0`` is the start pose.
    """

    link_names: list[str]
    times: np.ndarray  # [T]
    positions: np.ndarray  # [T, L, 3]
    quaternions: np.ndarray  # [T, L, 4] (w, x, y, z)
    front: np.ndarray  # [T, 3]


@dataclass(frozen=True)
class GrowthPlan:
    """Growth joints that move within each episode: every episode's own start and setpoints.

    A batch's plan gives each episode (row ``p``) its own body over its lifetime, on top of
    the batch's body (its structure, joints, ranges and caps): the root starts at
    ``start_height[p]``, every growth joint at ``start[p]`` (in
    :attr:`~morphdev.body.Body.growth_joints` order, m or rad), and during control step ``k``
    the growth servos hold ``setpoints[p, k]``. Without a plan every episode starts from the
    body's own start state and holds its setpoints (:attr:`~morphdev.body.Body.growth_setpoints`).

    Attributes:
        start: [P, G] each growth joint's position at the start of each episode.
        setpoints: [P, K, G] each growth joint's setpoint during each control step.
        start_height: [P] the root's start z (m).
    """

    start: np.ndarray
    setpoints: np.ndarray
    start_height: np.ndarray

    def __post_init__(self) -> None:
        p, g = np.shape(self.start)
        if np.ndim(self.setpoints) != 3 or np.shape(self.setpoints)[0] != p or np.shape(self.setpoints)[2] != g:
            raise ValueError(f"GrowthPlan: setpoints {np.shape(self.setpoints)} do not match start {(p, g)}")
        if np.shape(self.start_height) != (p,):
            raise ValueError(f"GrowthPlan: start_height {np.shape(self.start_height)} for {p} episodes")

    @property
    def size(self) -> int:
        """The number of episodes."""
        return len(self.start_height)

    def part(self, start: int, stop: int) -> GrowthPlan:
        """Episodes ``start`` to ``stop`` (a worker's slice of a batch)."""
        return GrowthPlan(self.start[start:stop], self.setpoints[start:stop], self.start_height[start:stop])

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The plan as three numpy arrays (what crosses into a worker); :meth:`from_arrays` rebuilds it."""
        return (np.asarray(self.start, dtype=float), np.asarray(self.setpoints, dtype=float),
                np.asarray(self.start_height, dtype=float))

    @classmethod
    def from_arrays(cls, arrays) -> GrowthPlan | None:
        """The plan of :meth:`arrays` (None for None)."""
        return None if arrays is None else cls(*arrays)


class JointProbe(NamedTuple):
    """One joint's servo record over an episode, one entry per physics step.

    ``times[i]`` is the simulated time after physics step i (s); ``positions[i]`` the joint
    position then (rad or m); ``efforts[i]`` the generalized force the servo applied during
    that step (N m or N), as the engine reports it.
    """

    times: np.ndarray  # [physics_steps]
    positions: np.ndarray  # [physics_steps]
    efforts: np.ndarray  # [physics_steps]


# A closed-loop policy: (control step, observation) -> joint targets [controls].
Policy = Callable[[int, np.ndarray], np.ndarray]


class Simulator(ABC):
    """A physics backend. One instance owns its engine state (one client, one model cache).

    Implementations are constructed as ``cls(config, episode)`` from plain config data, so
    worker processes can rebuild them from names and numbers.
    """

    #: Whether ``simulate_batch`` uses several native threads itself (``threads`` argument).
    native_batch: bool = False

    #: Whether the backend moves growth joints within an episode (``growth=``, a
    #: :class:`GrowthPlan`, in :meth:`simulate_batch`, :meth:`trajectory` and
    #: :meth:`simulate_policy`); the core refuses a lifetime development on one that does not.
    lifetime_growth: bool = False
    #: How far (m or rad) a growth joint may lag the setpoint ramp of a plan, as the
    #: conformance suite's ramp check asserts it.
    growth_ramp_tol: float = 0.003

    #: Whether the backend fills in :attr:`BatchResult.root_path` when its episode has
    #: ``fall`` other than ``none`` (in every path: batch, policy); the core refuses
    #: ``episode.fall`` on one that does not.
    reports_root_path: bool = False

    #: How repeatable an episode is: ``"bitwise"`` (the same controls give the same bits) or
    #: the largest fitness difference (m) between two runs of the same controls, e.g. 1e-9.
    #: The conformance suite (:mod:`morphdev.testing`) asserts what the backend declares.
    deterministic: str | float = 1e-9

    #: Whether the backend can report each link's ground contacts at every physics step
    #: (:meth:`report_contacts`, :attr:`BatchResult.contacts`); the core refuses a learner
    #: that needs them (a duty-factor descriptor) on one that cannot.
    reports_contacts: bool = False

    #: How close to the velocity cap the V-REP servo slews (relative), as the conformance
    #: suite's step-response check asserts it: a velocity constraint meets the cap exactly;
    #: a motor integrated implicitly approaches it over a few steps.
    servo_slew_rtol: float = 0.02
    #: How far (m) a growth joint may give way under the robot's weight, as the suite's sag
    #: check asserts it (0: the suite's own 0.25 mm); a velocity constraint holds exactly.
    servo_sag_prismatic_tol: float = 0.0

    def __init__(self, config, episode: EpisodeConfig):
        self.config = config
        self.episode = episode
        #: Whether :meth:`simulate_batch` and :meth:`simulate_policy` fill
        #: :attr:`BatchResult.contacts` (off unless :meth:`report_contacts` turned it on).
        self.contacts = False

    def report_contacts(self, on: bool = True) -> None:
        """Fill :attr:`BatchResult.contacts` from now on (``on=False``: stop). Reporting reads
        the engine's contacts after each physics step and changes no episode, bit for bit;
        a backend without :attr:`reports_contacts` raises NotImplementedError."""
        if on and not self.reports_contacts:
            raise NotImplementedError(f"{type(self).__name__} does not report contacts")
        self.contacts = bool(on)

    def no_contacts(self, episodes: int, links: int) -> np.ndarray:
        """An all-false contacts array [episodes, physics_steps, links], for a backend to fill."""
        return np.zeros((episodes, self.episode.physics_steps, links), dtype=bool)

    @abstractmethod
    def simulate_batch(self, body: Body, targets: np.ndarray, threads: int = 1,
                       growth: GrowthPlan | None = None) -> BatchResult:
        """Run one episode per row of ``targets`` [P, control_steps, body.n_controls] (rad).

        Each episode starts from the body's start pose: root at ``body.start_height``, all
        controlled joints at 0, growth joints at their setpoints (``body.growth_setpoints``,
        position and target). Target ``targets[p, k]`` is applied during control step k. Must
        never raise on a physics blow-up: mark the episode in ``unstable`` instead.

        ``growth`` (backends with :attr:`lifetime_growth` only; the core passes it only then):
        each episode's own start height, growth joints' start and per-step setpoints instead
        (:class:`GrowthPlan`); the front point's start is then each episode's own.
        """

    @abstractmethod
    def trajectory(self, body: Body, targets: np.ndarray, growth: GrowthPlan | None = None) -> Trajectory:
        """Re-run one episode (``targets`` [control_steps, controls]) capturing link poses;
        ``growth`` is a one-episode plan (as in :meth:`simulate_batch`)."""

    def simulate_policy(self, body: Body, policy: Policy, growth: GrowthPlan | None = None) -> BatchResult:
        """One closed-loop episode; the observation is the controlled joints' positions;
        ``growth`` is a one-episode plan (as in :meth:`simulate_batch`).

        Backends that cannot step under Python control raise NotImplementedError.
        """
        raise NotImplementedError(f"{type(self).__name__} has no closed-loop path")

    def probe_joint(self, body: Body, joint_name: str, targets: np.ndarray) -> JointProbe:
        """Optional: run one episode (``targets`` [control_steps, controls], as in
        :meth:`trajectory`) recording joint ``joint_name``'s position and applied servo
        effort at every physics step. The conformance suite uses it to check the effort
        caps; backends that cannot report efforts raise NotImplementedError.
        """
        raise NotImplementedError(f"{type(self).__name__} does not report joint efforts")

    def model_mass(self, body: Body) -> float:
        """Optional: the total mass (kg) of ``body`` as compiled into the engine's model.

        The conformance suite compares it with ``body.total_mass``; backends that cannot
        read it back raise NotImplementedError.
        """
        raise NotImplementedError(f"{type(self).__name__} does not report its model's mass")

    def close(self) -> None:
        """Release engine resources (clients, threads)."""

    @staticmethod
    def engine_version() -> str:
        """The engine library's version, for summary.json."""
        return "unknown"


def wants_root_path(episode: EpisodeConfig) -> bool:
    """Whether a batch's :attr:`BatchResult.root_path` is asked for (``episode.fall``)."""
    return getattr(episode, "fall", "none") != "none"


def padded_path(poses: list, control_steps: int) -> np.ndarray:
    """A root path [control_steps + 1, 7] from the poses an episode reached (the start and
    one per finished control step), NaN where it stopped early (a blow-up)."""
    out = np.full((control_steps + 1, 7), np.nan)
    if poses:
        got = np.asarray(poses, dtype=float)[: control_steps + 1]
        out[: len(got)] = got
    return out
