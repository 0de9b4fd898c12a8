"""Compile an engine-neutral :class:`~morphdev.body.Body` into a MuJoCo model with ``MjSpec``.

One MuJoCo body per link (frames axis-aligned, as the Body promises), one box geom each with
the link's mass (MuJoCo derives the box's inertia from the geom), a free joint on the root,
a hinge or slide joint per Joint with a position servo capped at the joint's ``max_effort``,
a ground plane, and a site at ``body.front`` (the fitness point).

Actuator order: the controlled joints first, in ``body.controlled`` order (so ``ctrl[:A]``
are the learner's targets), then the growth joints (held at ``body.extension``).
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from morphdev.body import Body

from .config import MujocoConfig

# Contact filtering: robot geoms collide with the ground only, never with each other.
# MuJoCo collides a pair when (contype1 & conaffinity2) or (contype2 & conaffinity1).
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 1
GROUND_CONTYPE, GROUND_CONAFFINITY = 1, 2

_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "discrete": mujoco.mjtIntegrator.mjINT_DISCRETE,
}


@dataclass
class Compiled:
    """A compiled body and the indices the simulator needs."""

    model: mujoco.MjModel
    root_qpos: int  # qpos address of the free joint (x, y, z, qw, qx, qy, qz)
    control_qpos: np.ndarray  # qpos addresses of the controlled joints, controller order
    growth_qpos: np.ndarray  # qpos addresses of the growth joints
    n_controls: int  # the first n_controls actuators are the controller's
    link_bodies: np.ndarray  # MuJoCo body id of each link, link order
    link_geoms: np.ndarray  # geom id of each link's box, link order
    front_site: int
    initial_qpos: np.ndarray  # the start pose (root raised, growth joints extended)
    initial_ctrl: np.ndarray  # controlled targets 0, growth targets = extension


def build_spec(body: Body, config: MujocoConfig, timestep: float) -> mujoco.MjSpec:
    """The MjSpec of ``body`` (not compiled)."""
    spec = mujoco.MjSpec()
    spec.modelname = body.name
    spec.compiler.degree = False  # the Body gives radians; MjSpec defaults to degrees, as MJCF does
    spec.option.timestep = timestep
    spec.option.integrator = _INTEGRATORS[config.integrator]
    spec.option.iterations = config.solver_iterations
    spec.option.cone = (
        mujoco.mjtCone.mjCONE_ELLIPTIC if config.cone == "elliptic" else mujoco.mjtCone.mjCONE_PYRAMIDAL
    )
    solref = [config.contact_timeconst, config.contact_dampratio]
    friction = [body.friction, 0.005, 0.0001]  # sliding from the body; MuJoCo's default torsion/rolling

    spec.worldbody.add_geom(
        name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05],
        contype=GROUND_CONTYPE, conaffinity=GROUND_CONAFFINITY, friction=friction, solref=solref,
    )
    bodies: dict[str, mujoco.MjsBody] = {}
    for link in body.links:
        if link.parent is None:
            mj_body = spec.worldbody.add_body(name=link.name, pos=[0.0, 0.0, body.start_height])
            mj_body.add_freejoint(name="root")
        else:
            mj_body = bodies[link.parent].add_body(name=link.name, pos=list(link.origin))
            j = link.joint
            revolute = j.kind == "revolute"
            mj_body.add_joint(
                name=j.name,
                type=mujoco.mjtJoint.mjJNT_HINGE if revolute else mujoco.mjtJoint.mjJNT_SLIDE,
                axis=list(j.axis), range=[j.lower, j.upper], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                armature=config.revolute_armature if revolute else config.prismatic_armature,
            )
        bodies[link.name] = mj_body
        mj_body.add_geom(
            name=f"{link.name}_box", type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[s / 2 for s in link.size], pos=list(link.center), mass=link.mass,
            contype=ROBOT_CONTYPE, conaffinity=ROBOT_CONAFFINITY, friction=friction, solref=solref,
        )
    bodies[body.root.name].add_site(name="front", pos=list(body.front), size=[0.005, 0.005, 0.005])

    controlled = [j for _, j in body.joints if j.role == "control"]
    growth = [j for _, j in body.joints if j.role != "control"]
    for j in controlled + growth:
        revolute = j.kind == "revolute"
        act = spec.add_actuator(name=j.name, target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(
            kp=config.revolute_kp if revolute else config.prismatic_kp,
            kv=config.revolute_kv if revolute else config.prismatic_kv,
        )
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-j.max_effort, j.max_effort]
        # Targets outside the joint's range are clamped, as a real servo's setpoint would be.
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [j.lower, j.upper]
    return spec


def compile_body(body: Body, config: MujocoConfig, timestep: float) -> Compiled:
    """Compile ``body`` and collect the indices of its joints, links and front site."""
    model = build_spec(body, config, timestep).compile()
    jnt = lambda name: int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)])
    control_qpos = np.array([jnt(j.name) for j in body.controlled], dtype=int)
    growth_qpos = np.array([jnt(j.name) for j in body.growth_joints], dtype=int)
    root_qpos = jnt("root")
    qpos = model.qpos0.copy()
    qpos[root_qpos : root_qpos + 7] = [0.0, 0.0, body.start_height, 1.0, 0.0, 0.0, 0.0]
    qpos[growth_qpos] = body.extension
    ctrl = np.zeros(model.nu)
    ctrl[body.n_controls :] = body.extension
    return Compiled(
        model=model,
        root_qpos=root_qpos,
        control_qpos=control_qpos,
        growth_qpos=growth_qpos,
        n_controls=body.n_controls,
        link_bodies=np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, l.name) for l in body.links]),
        link_geoms=np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{l.name}_box") for l in body.links]),
        front_site=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "front"),
        initial_qpos=qpos,
        initial_ctrl=ctrl,
    )
