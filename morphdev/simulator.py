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
    """

    front_start: np.ndarray
    front_end: np.ndarray
    unstable: np.ndarray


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

    #: How repeatable an episode is: ``"bitwise"`` (the same controls give the same bits) or
    #: the largest fitness difference (m) between two runs of the same controls, e.g. 1e-9.
    #: The conformance suite (:mod:`morphdev.testing`) asserts what the backend declares.
    deterministic: str | float = 1e-9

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

    @abstractmethod
    def simulate_batch(self, body: Body, targets: np.ndarray, threads: int = 1) -> BatchResult:
        """Run one episode per row of ``targets`` [P, control_steps, body.n_controls] (rad).

        Each episode starts from the body's start pose: root at ``body.start_height``, all
        controlled joints at 0, growth joints at their setpoints (``body.growth_setpoints``,
        position and target). Target ``targets[p, k]`` is applied during control step k. Must
        never raise on a physics blow-up: mark the episode in ``unstable`` instead.
        """

    @abstractmethod
    def trajectory(self, body: Body, targets: np.ndarray) -> Trajectory:
        """Re-run one episode (``targets`` [control_steps, controls]) capturing link poses."""

    def simulate_policy(self, body: Body, policy: Policy) -> BatchResult:
        """One closed-loop episode; the observation is the controlled joints' positions.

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
