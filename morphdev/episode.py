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
    # What a fall does (:func:`score_falls`): "none" nothing (the paper's episode); "end" the
    # episode is scored as if it had ended at the fall (the front point where it was then);
    # "zero" a fallen episode scores 0. A fall, checked at the start pose and after every
    # control step on the root link: "tilt" its up axis more than fall_angle degrees from
    # vertical, "touch" its box's lowest corner within fall_height (m) of the ground.
    fall: str = "none"
    fall_when: str = "tilt_or_touch"
    fall_angle: float = 60.0
    fall_height: float = 0.005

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
#: What a fall does to an episode's score (``episode.fall``), and what counts as one (``episode.fall_when``).
FALLS = ("none", "end", "zero")
FALL_WHEN = ("tilt_or_touch", "tilt", "touch")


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


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v`` [..., 3] rotated by unit quaternions ``q`` [..., 4], (w, x, y, z)."""
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


_CORNERS = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])


def fallen_at(root_path: np.ndarray, body, ep: EpisodeConfig) -> np.ndarray:
    """For each episode of ``root_path`` [P, K + 1, 7] (the root link's frame: position and
    (w, x, y, z) orientation at the start pose and after each control step, as
    ``BatchResult.root_path`` holds it), the first entry at which it has fallen, -1 for none.

    Fallen (``ep.fall_when``): ``tilt``, the root's up axis more than ``ep.fall_angle`` degrees
    from vertical; ``touch``, the lowest corner of the root's box within ``ep.fall_height`` of
    the ground (z = 0); ``tilt_or_touch``, either. Entries that are not finite (after a blow-up)
    never count: such an episode is unstable and scored as one.
    """
    path = np.asarray(root_path, dtype=float)
    pos, quat = path[..., :3], path[..., 3:7]
    down = np.zeros(path.shape[:-1], dtype=bool)
    with np.errstate(invalid="ignore"):
        if ep.fall_when in ("tilt", "tilt_or_touch"):
            up_z = 1.0 - 2.0 * (quat[..., 1] ** 2 + quat[..., 2] ** 2)  # the rotation's (z, z) entry
            down |= up_z < np.cos(np.radians(ep.fall_angle))
        if ep.fall_when in ("touch", "tilt_or_touch"):
            root = body.root
            local = np.asarray(root.center, dtype=float) + _CORNERS * np.asarray(root.size, dtype=float)
            corners = np.broadcast_to(local, (*quat.shape[:-1], 8, 3))
            z = pos[..., None, 2] + _rotate(quat[..., None, :], corners)[..., 2]
            down |= z.min(axis=-1) <= ep.fall_height
    down &= np.all(np.isfinite(path), axis=-1)
    first = np.argmax(down, axis=1)
    return np.where(down.any(axis=1), first, -1)


def front_on_path(root_path: np.ndarray, body) -> np.ndarray:
    """The front point's world position [..., 3] at root poses ``root_path`` [..., 7]."""
    path = np.asarray(root_path, dtype=float)
    front = np.broadcast_to(np.asarray(body.front, dtype=float), (*path.shape[:-1], 3))
    return path[..., :3] + _rotate(path[..., 3:7], front)


def score_falls(fitness: np.ndarray, unstable: np.ndarray, raw, body, ep: EpisodeConfig
                ) -> tuple[np.ndarray, np.ndarray]:
    """Fitness [P] with the falls of ``ep.fall`` scored, and which episodes fell [P].

    ``fitness`` and ``unstable`` are :func:`fitness_from`'s of ``raw`` (a ``BatchResult``
    whose ``root_path`` the backend filled in). ``end``: a fallen episode is scored where its
    front point was at the fall, as if the episode had ended there; ``zero``: it scores 0.
    An unstable episode keeps ``ep.unstable_fitness`` and is not counted as fallen.
    """
    if raw.root_path is None:
        raise RuntimeError(f"episode.fall={ep.fall}: the simulator returned no root path (BatchResult.root_path)")
    at = fallen_at(raw.root_path, body, ep)
    fell = (at >= 0) & ~np.asarray(unstable, dtype=bool)
    if not fell.any():
        return fitness, fell
    if ep.fall == "zero":
        return np.where(fell, 0.0, fitness), fell
    rows = np.flatnonzero(fell)
    end = np.array(raw.front_end, dtype=float, copy=True)
    end[rows] = front_on_path(np.asarray(raw.root_path)[rows, at[rows]], body)
    scored, _ = fitness_from(raw.front_start, end, unstable, ep, body.front_x0)
    return np.where(fell, scored, fitness), fell
