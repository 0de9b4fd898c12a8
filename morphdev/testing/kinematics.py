"""Joint positions recovered from a :class:`~morphdev.simulator.Trajectory`, engine-neutrally.

Every body frame is axis-aligned at zero pose, so a revolute joint's angle is the rotation of
the child relative to its parent about the joint axis, and a prismatic joint's position is
the child origin's displacement along the axis, both in the parent frame. This lets the
conformance suite read joint positions from any backend's link poses.
"""
from __future__ import annotations

import numpy as np

from morphdev.body import Body
from morphdev.simulator import Trajectory


def quat_conj(q: np.ndarray) -> np.ndarray:
    """Conjugate of quaternions (w, x, y, z) [..., 4]."""
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions (w, x, y, z) [..., 4]."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ], axis=-1)


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` [..., 3] by unit quaternions ``q`` (w, x, y, z) [..., 4]."""
    w = q[..., :1]
    u = q[..., 1:]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def link_origins(body: Body, traj: Trajectory) -> np.ndarray:
    """World positions [T, L, 3] of every link's frame origin (the box centre minus ``center``)."""
    centers = np.array([link.center for link in body.links], dtype=float)  # [L, 3]
    return traj.positions - quat_rotate(traj.quaternions, np.broadcast_to(centers, traj.positions.shape))


def joint_positions(body: Body, traj: Trajectory) -> dict[str, np.ndarray]:
    """Every joint's position over the trajectory, {joint name: [T]} (rad or m)."""
    names = list(traj.link_names)
    origins = link_origins(body, traj)
    out: dict[str, np.ndarray] = {}
    for link in body.links[1:]:
        joint = link.joint
        c, p = names.index(link.name), names.index(link.parent)
        qp, qc = traj.quaternions[:, p], traj.quaternions[:, c]
        axis = np.asarray(joint.axis, dtype=float)
        if joint.kind == "revolute":
            rel = quat_mul(quat_conj(qp), qc)  # child relative to parent: rot(axis, angle)
            out[joint.name] = 2.0 * np.arctan2(rel[:, 1:] @ axis, rel[:, 0])
            # q and -q are one rotation: fold the angle into (-pi, pi].
            out[joint.name] = (out[joint.name] + np.pi) % (2 * np.pi) - np.pi
        else:
            local = quat_rotate(quat_conj(qp), origins[:, c] - origins[:, p])
            out[joint.name] = (local - np.asarray(link.origin, dtype=float)) @ axis
    return out
