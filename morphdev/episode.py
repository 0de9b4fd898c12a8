"""What one episode is, independent of the engine: timing, controller inputs, fitness.

Defaults follow the authors' code (docs/paper.md): 30 control steps of 100 ms,
5 ms physics steps (600 an episode), input 2.0 * sin(1.0 * k) at control step k plus a
constant bias of 1.0; fitness is the head's final x (its start offset included).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class EpisodeConfig:
    """Episode timing and the open-loop inputs. Shared by every backend."""

    control_steps: int = 30
    control_dt: float = 0.1
    physics_dt: float = 0.005
    input_amplitude: float = 2.0
    input_frequency: float = 1.0
    # "step": the sine's argument is the control-step index (the authors' code);
    # "seconds": it is the time in seconds (the paper's text).
    input_time: str = "step"
    bias: float = 1.0
    # "head_x": the front point's final x in the robot's own frame (the authors' code: the
    # head's world x, its 0.16 m start offset included); "forward": its +x displacement;
    # "distance": its horizontal distance.
    fitness: str = "head_x"
    # Given to an episode whose physics blew up (NaN, flew away): below any reachable score.
    unstable_fitness: float = -10.0
    # A body farther than this from its start (m) counts as blown up.
    max_travel: float = 50.0
    # Physics steps at zero targets (growth joints at their start) before the first control
    # step: the authors' episode starts with one 50 ms V-REP simulation step (10 steps of
    # 5 ms) before the controller's first output. Their displacement counts in the fitness.
    preroll_steps: int = 0

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return int(round(self.control_dt / self.physics_dt))

    @property
    def physics_steps(self) -> int:
        """Physics steps of the control steps (the preroll's not included)."""
        return self.substeps * self.control_steps

    @property
    def duration(self) -> float:
        return self.control_steps * self.control_dt


def open_loop_inputs(ep: EpisodeConfig) -> np.ndarray:
    """The controller inputs of every control step, shape [control_steps, 2]: sine, bias."""
    k = np.arange(ep.control_steps, dtype=float)
    t = k if ep.input_time == "step" else k * ep.control_dt
    sine = ep.input_amplitude * np.sin(ep.input_frequency * t)
    return np.stack([sine, np.full_like(sine, ep.bias)], axis=1)


FITNESSES = ("head_x", "forward", "distance")


def fitness_from(
    start: np.ndarray, end: np.ndarray, unstable: np.ndarray, ep: EpisodeConfig, front_x0: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Fitness of a batch of episodes from the front point's start and end positions [P, 3].

    ``front_x0`` is the front point's start x in the robot's own frame (``Body.front_x0``);
    only ``head_x`` uses it.

    Returns (fitness [P], unstable [P]). Unstable episodes (flagged by the backend, non-finite,
    or farther than ``ep.max_travel``) get ``ep.unstable_fitness``.
    """
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    delta = end - start
    if ep.fitness == "head_x":
        fit = front_x0 + delta[:, 0]
    elif ep.fitness == "forward":
        fit = delta[:, 0]
    else:
        fit = np.hypot(delta[:, 0], delta[:, 1])
    bad = np.asarray(unstable, dtype=bool) | ~np.isfinite(fit)
    bad |= ~np.all(np.isfinite(delta), axis=1)
    bad |= np.linalg.norm(np.nan_to_num(delta, nan=np.inf), axis=1) > ep.max_travel
    return np.where(bad, ep.unstable_fitness, fit), bad
