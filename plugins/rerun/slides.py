"""The slides of a body's prismatic joints along a trajectory: where each joint's travel runs.

A prismatic joint moves its child link along its axis; drawn as boxes alone, a child slid
out (the legged family's tibia, lowered by the growth) floats apart from its parent. A
joint's slide is the segment from its anchor at position 0 (``Link.origin``, in the
parent's frame) to the child's frame origin at that moment: its length is the joint's
position. Recordings store it (``episode/slides``) and renders draw it.
"""
from __future__ import annotations

import numpy as np

from morphdev.body import Body
from morphdev.simulator import Trajectory


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v`` [..., 3] rotated by unit quaternions ``q`` [..., 4] given as (w, x, y, z)."""
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def slides(body: Body, trajectory: Trajectory) -> np.ndarray:
    """[T, S, 2, 3]: each prismatic joint's slide (anchor, child's origin) at every frame, in
    link order; S = 0 for a body without prismatic joints."""
    index = {name: i for i, name in enumerate(trajectory.link_names)}
    pos = np.asarray(trajectory.positions, dtype=float)
    quat = np.asarray(trajectory.quaternions, dtype=float)
    out = []
    for link in body.links:
        if link.joint is None or link.joint.kind != "prismatic" or link.name not in index:
            continue
        parent = body.link(link.parent)
        c, p = index[link.name], index[parent.name]
        child_origin = pos[:, c] - rotate(quat[:, c], np.asarray(link.center, dtype=float))
        parent_origin = pos[:, p] - rotate(quat[:, p], np.asarray(parent.center, dtype=float))
        anchor = parent_origin + rotate(quat[:, p], np.asarray(link.origin, dtype=float))
        out.append(np.stack([anchor, child_origin], axis=1))
    if not out:
        return np.zeros((len(pos), 0, 2, 3))
    return np.stack(out, axis=1)
