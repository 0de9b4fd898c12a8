"""A body loaded into a pybullet client, and the per-body settings given to it without a reload.

One loaded model serves every body of the same structure (``Body.structure_key`` without
the joints' limits and caps, :data:`SETTABLE`). What differs between such bodies is given
to the loaded model by :func:`pose`, and it then steps as a fresh load of that body,
bit for bit (tested):

- the start state: the base at the start height, the joints at their start positions,
  saved with ``saveState`` for every episode's ``restoreState``;
- the joints' limits, with ``changeDynamics(jointLowerLimit, jointUpperLimit)`` (it updates
  the limit constraint the importer made; the solver's rows stay in their order);
- the servo caps, which reach the motors with every motor command anyway (the URDF's
  ``effort`` is not read by pybullet's motors).

The saved start state includes the contacts at the start pose (``performCollisionDetection``
before ``saveState``). Without them an episode inherited the contact points the previous
episode ended with: ``restoreState`` overwrites the contact manifolds its snapshot holds
and keeps any others, so a robot that ended standing where the next one starts carried
the old points (and their warm-start impulses) into it, ~1e-6 m of difference in a
second. With them every episode starts from the same contacts; a robot that walks away
from its start (where the old points were all dropped) gives the same bits as before.
"""
from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass

from morphdev.body import Body

from .urdf import body_to_urdf, bullet_accepts

#: Joint fields :func:`pose` gives a loaded model (left out of its cache key).
SETTABLE = ("lower", "upper", "target_lower", "target_upper", "max_effort")


@dataclass
class Model:
    """A body loaded into a client, with its saved start state."""

    structure: tuple  # body.structure_key(*SETTABLE): what the loaded URDF fixes
    posed: tuple  # body.key() of the body whose start state, limits and caps it holds
    uid: int
    state: int
    links: list[str]  # link names in body order (root first)
    control: list[int]  # pybullet joint indices of the controlled joints, controller order
    growth: list[int]  # joint indices of the growth joints
    control_effort: list[float]
    growth_effort: list[float]
    control_velocity: list[float]  # Joint.max_velocity of each controlled joint (inf: no cap)
    growth_velocity: list[float]
    joint_index: dict[str, int]
    link_index: list[int]  # pybullet link index of body.links[1:], in body order


def load(p, cid: int, body: Body, balanced: bool = False) -> Model:
    """Load ``body`` into client ``cid`` of the pybullet module ``p`` and save its start state;
    ``balanced``: every link's moments as :meth:`~morphdev.body.Link.balanced` gives them."""
    own = body.balanced() if balanced else body
    fd, path = tempfile.mkstemp(suffix=".urdf", prefix="morphdev_")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(body_to_urdf(own, loadable=True))
        ox, oy, _ = body.root.origin
        uid = p.loadURDF(
            path, basePosition=(ox, oy, body.start_height), flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid,
        )
    finally:
        os.unlink(path)
    # pybullet numbers joints in its own parse order: map by name, never by position.
    index: dict[str, int] = {}
    child: dict[str, int] = {}
    for i in range(p.getNumJoints(uid, physicsClientId=cid)):
        info = p.getJointInfo(uid, i, physicsClientId=cid)
        index[info[1].decode()] = i
        child[info[12].decode()] = i
    for i in range(-1, p.getNumJoints(uid, physicsClientId=cid)):
        p.changeDynamics(
            uid, i, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
            lateralFriction=body.friction, restitution=0.0, physicsClientId=cid,
        )
    # Moments the URDF importer would have zeroed (body_to_urdf wrote a placeholder):
    # changeDynamics takes them as they are. restoreState leaves them alone.
    for link in own.links:
        if not bullet_accepts(link.principal_inertia()):
            i = -1 if link.joint is None else child[link.name]
            p.changeDynamics(uid, i, localInertiaDiagonal=link.principal_inertia(), physicsClientId=cid)
    control = [index[j.name] for j in body.controlled]
    growth = [index[j.name] for j in body.growth_joints]
    for i in control:
        p.resetJointState(uid, i, 0.0, 0.0, physicsClientId=cid)
    for i, setpoint in zip(growth, body.growth_setpoints):
        p.resetJointState(uid, i, setpoint, 0.0, physicsClientId=cid)
    return Model(
        structure=body.structure_key(*SETTABLE), posed=body.key(), uid=uid, state=_save(p, cid),
        links=[l.name for l in body.links], control=control, growth=growth,
        control_effort=[j.max_effort for j in body.controlled],
        growth_effort=[j.max_effort for j in body.growth_joints],
        control_velocity=[j.max_velocity for j in body.controlled],
        growth_velocity=[j.max_velocity for j in body.growth_joints], joint_index=index,
        link_index=[child[l.name] for l in body.links[1:]],
    )


def _save(p, cid: int) -> int:
    """Save the client's state with the contacts at its current pose (module docstring)."""
    p.performCollisionDetection(physicsClientId=cid)
    return p.saveState(physicsClientId=cid)


def pose(p, cid: int, m: Model, body: Body) -> None:
    """Give the loaded ``m`` the start state, limits and caps of ``body`` (of its structure)."""
    # From the saved start state: no velocities, and the contacts of a start pose.
    p.restoreState(m.state, physicsClientId=cid)
    ox, oy, _ = body.root.origin
    cx, cy, cz = body.root.center
    # The base pose pybullet sets is the root's inertial frame, at the box centre; a load
    # places the link frame, at the root's origin.
    p.resetBasePositionAndOrientation(
        m.uid, (ox + cx, oy + cy, body.start_height + cz), (0.0, 0.0, 0.0, 1.0), physicsClientId=cid)
    for i in m.control:
        p.resetJointState(m.uid, i, 0.0, 0.0, physicsClientId=cid)
    for i, setpoint in zip(m.growth, body.growth_setpoints):
        p.resetJointState(m.uid, i, setpoint, 0.0, physicsClientId=cid)
    for _, j in body.joints:
        p.changeDynamics(m.uid, m.joint_index[j.name], jointLowerLimit=j.lower, jointUpperLimit=j.upper,
                         physicsClientId=cid)
    p.removeState(m.state, physicsClientId=cid)
    m.state = _save(p, cid)
    m.control_effort = [j.max_effort for j in body.controlled]
    m.growth_effort = [j.max_effort for j in body.growth_joints]
    m.posed = body.key()
