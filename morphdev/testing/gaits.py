"""Fixed open-loop gaits for the legged family (joint names ``leg<i><l|r>_<swing|lift>``).

Conventions of the legged morphology: whether a positive swing target moves a foot forward
or backward depends on the layout (its swing axes), so the gait reads it from each joint's
axis; any lift away from 0 raises the foot (the femur hangs down at 0).
"""
from __future__ import annotations

import re

import numpy as np

from morphdev.body import Body

_NAME = re.compile(r"leg(\d+)([lr])_(swing|lift)$")


def backward_sign(axis: tuple, side: str) -> float:
    """+1 if a positive target on this swing joint moves its foot backwards, else -1.

    A foot at y = +-r turned by theta about the axis (0, 0, a_z) moves by -+a_z r sin(theta)
    along x (left side: +r).
    """
    return axis[2] * (1.0 if side == "l" else -1.0)


def trot(
    body: Body,
    control_steps: int,
    period: float = 6.0,
    swing: float = 0.4,
    lift: float = 0.5,
    direction: float = 1.0,
) -> np.ndarray:
    """A trot: diagonal legs in phase, targets [control_steps, controls] (rad).

    Leg phase ``phi_k = 2 pi k / period`` (+ pi for every other leg along the diagonal);
    swing ``= direction * swing * cos(phi)``, lift ``= lift * max(0, sin(phi))``, so a foot is
    raised while it swings forward and pushes backwards on the ground: ``direction=+1``
    walks forward (+x), ``-1`` backward. ``period`` is in control steps.
    """
    joints = body.controlled
    names = [j.name for j in joints]
    k = np.arange(control_steps, dtype=float)
    out = np.zeros((control_steps, len(names)))
    for a, name in enumerate(names):
        m = _NAME.match(name)
        if m is None:
            raise ValueError(f"trot: joint {name!r} is not a legged-family swing/lift joint")
        pair, side, kind = int(m.group(1)), m.group(2), m.group(3)
        phi = 2 * np.pi * k / period + np.pi * ((pair + (side == "r")) % 2)
        if kind == "swing":
            out[:, a] = direction * swing * np.cos(phi) * backward_sign(joints[a].axis, side)
        else:
            out[:, a] = lift * np.maximum(0.0, np.sin(phi))
    return out
