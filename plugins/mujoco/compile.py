"""Compile an engine-neutral :class:`~morphdev.body.Body` into a MuJoCo model with ``MjSpec``.

One MuJoCo body per link (frames axis-aligned, as the Body promises), one box geom each with
the link's mass (MuJoCo derives a solid box's inertia from the geom, or the link's explicit
``inertia`` is given to the body), a free joint on the root, a hinge or slide joint per Joint
with its servo (below), a ground plane, and a site at ``body.front`` (the fitness point).

Servos (``config.servo``):

- ``vrep``, the authors' V-REP law: each physics step the motor is asked for the velocity
  v = clip(P e / dt, +-v_max) (e the position error) and reaches it with at most the joint's
  ``max_effort``. MuJoCo has no clip inside an actuator, so the law is built from parts it
  has: a position actuator with gain k P / dt and no damping whose force range is
  +-k v_max gives k clip(P e / dt, +-v_max); a second, damping-only actuator gives -k qdot;
  their sum is k (clip(P e / dt, +-v_max) - qdot), a velocity servo of gain k, and the
  joint's ``actfrcrange`` caps that sum at ``max_effort``. The gain is set per joint from
  its effective inertia I at the start pose, k = ``vrep_stiffness`` I / dt: the velocity
  term is integrated implicitly, so the motor closes the fraction c / (1 + c) of its
  velocity error each step (c = ``vrep_stiffness``); when the cap binds, MuJoCo applies the
  capped force explicitly, which overshoots the commanded velocity if k > I / dt (a servo
  much stiffer than its load chatters between +-cap). So c trades the sag under load
  (the load / (k P / dt)) against that chatter; ODE solves the motor as a constraint and
  has neither. Growth joints carry the robot's weight and hold one target all episode:
  ``vrep_growth_stiffness`` (10) keeps them within ~1.3 mm standing and below their 50 N cap
  while walking; a far stiffer c (100) sags less standing but sits at the cap and
  chatters under a walking robot's impacts, its legs giving way by up to 25 mm.
- ``pd``: a position servo kp e - kv qdot capped at ``max_effort`` (morphdev's earlier servo).

One compiled model serves every body of the same structure: :func:`~.model.pose` writes a
body's start height, joint and target ranges, caps and V-REP gains into it (the fields a
compile of that body gives), so a growing robot is compiled once.

Actuator order: the controlled joints first, in ``body.controlled`` order (so ``ctrl[:A]``
are the learner's targets), then the growth joints (each held at its setpoint, ``body.setpoint(joint)``), then (V-REP
servo only) one damping actuator per joint, whose ctrl is unused.
"""
from __future__ import annotations

import mujoco
import numpy as np

from morphdev.body import Body

from .config import MujocoConfig
from .model import SETTABLE, Compiled, pose, set_vrep_gains

__all__ = ["SETTABLE", "Compiled", "build_spec", "compile_body", "pose", "set_vrep_gains"]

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


# How far (m) a link's touch site reaches beyond its box on every side: the contact point
# of a box pressed into the ground lies on or just inside the box, within this of its faces.
TOUCH_MARGIN = 0.002


def build_spec(body: Body, config: MujocoConfig, timestep: float, contacts: bool = False) -> mujoco.MjSpec:
    """The MjSpec of ``body`` (not compiled); ``contacts``: with one touch sensor per link
    (:func:`add_touch_sensors`)."""
    spec = mujoco.MjSpec()
    spec.modelname = body.name
    spec.compiler.degree = False  # the Body gives radians; MjSpec defaults to degrees, as MJCF does
    # The authors' scenes store inertias that no rigid body can have (A + B < C); MuJoCo
    # refuses them, so such a link gets the mean of its three moments on every axis.
    spec.compiler.balanceinertia = True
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
                # A stiffer limit than MuJoCo's default 0.02 s: pybullet and DART stop a joint
                # at its range, and the scenes' robots land hard enough to pass a soft one.
                solref_limit=[config.limit_timeconst, 1.0],
                armature=config.revolute_armature if revolute else config.prismatic_armature,
            )
        bodies[link.name] = mj_body
        geom = mj_body.add_geom(
            name=f"{link.name}_box", type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[s / 2 for s in link.size], pos=list(link.center), mass=link.mass,
            contype=ROBOT_CONTYPE, conaffinity=ROBOT_CONAFFINITY, friction=friction, solref=solref,
        )
        if link.inertia is not None:
            # An explicit inertial replaces the geom's (compiler.inertiafromgeom is "auto").
            mj_body.explicitinertial = True
            mj_body.mass = link.mass
            mj_body.ipos = list(link.center)
            mj_body.inertia = list(link.inertia)
            geom.mass = 0.0
    bodies[body.root.name].add_site(name="front", pos=list(body.front), size=[0.005, 0.005, 0.005])

    controlled = [j for _, j in body.joints if j.role == "control"]
    growth = [j for _, j in body.joints if j.role != "control"]
    if config.servo == "vrep":
        _vrep_servos(spec, controlled + growth, config, timestep)
    else:
        _pd_servos(spec, controlled + growth, config)
    if contacts:
        add_touch_sensors(spec, body)
    return spec


def add_touch_sensors(spec: mujoco.MjSpec, body: Body) -> None:
    """One touch sensor per link, in link order (``sensordata[l]``): the normal force of the
    contacts inside a box site around the link's box. Robot geoms touch nothing but the
    ground, so a positive reading is a ground contact. Sensors only read the contact forces
    after the solver has computed them: every episode runs as without them, bit for bit."""
    for link in body.links:
        site = spec.body(link.name).add_site(
            name=f"{link.name}_touch", type=mujoco.mjtGeom.mjGEOM_BOX, pos=list(link.center),
            size=[s / 2 + TOUCH_MARGIN for s in link.size], group=5)
        spec.add_sensor(name=f"{link.name}_touch", type=mujoco.mjtSensor.mjSENS_TOUCH,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=site.name)


def _target_actuator(spec: mujoco.MjSpec, j) -> mujoco.MjsActuator:
    act = spec.add_actuator(name=j.name, target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    # Targets outside the target range are clamped, as a real servo's setpoint would be.
    act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.ctrlrange = list(j.target_range)
    return act


def _pd_servos(spec: mujoco.MjSpec, joints: list, config: MujocoConfig) -> None:
    for j in joints:
        revolute = j.kind == "revolute"
        act = _target_actuator(spec, j)
        act.set_to_position(
            kp=config.revolute_kp if revolute else config.prismatic_kp,
            kv=config.revolute_kv if revolute else config.prismatic_kv,
        )
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-j.max_effort, j.max_effort]


def _vrep_servos(spec: mujoco.MjSpec, joints: list, config: MujocoConfig, timestep: float) -> None:
    """The two actuators of each joint, with unit gain; :func:`set_vrep_gains` scales them."""
    for j in joints:
        act = _target_actuator(spec, j)
        act.set_to_position(kp=config.servo_p / timestep, kv=0.0)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-j.max_velocity, j.max_velocity]
        joint = spec.joint(j.name)
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.actfrcrange = [-j.max_effort, j.max_effort]
    for j in joints:
        damper = spec.add_actuator(name=f"{j.name}_damping", target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        damper.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        damper.gainprm[0] = 0.0
        damper.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        damper.biasprm[:3] = [0.0, 0.0, -1.0]


def given_inertia(model: mujoco.MjModel, body: Body) -> None:
    """Write each link's own principal moments into the compiled ``model`` (``sim.inertia=given``).

    The compiler balanced the links whose moments break the triangle inequality; MuJoCo's
    runtime takes them as they are (they stay positive, and the body frames' inertial axes are
    the links' own: the spec gives diagonal moments, so ``body_iquat`` is the identity).
    ``mj_setConst`` (in :func:`~.model.pose`) then derives the constants from them.
    """
    for link in body.links:
        if link.inertia is not None:
            model.body_inertia[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, link.name)] = link.inertia


def compile_body(body: Body, config: MujocoConfig, timestep: float, spec: mujoco.MjSpec | None = None,
                 contacts: bool = False) -> Compiled:
    """Compile ``body``, collect the indices of its joints, links and front site, and
    :func:`~.model.pose` it (start state, V-REP gains).

    ``spec`` is ``build_spec(body, config, timestep)`` if the caller keeps it (the export
    copies the posed model back into it); None builds one (``contacts``: with touch sensors).
    """
    model = (spec if spec is not None else build_spec(body, config, timestep, contacts)).compile()
    if config.inertia == "given":
        given_inertia(model, body)
    name2id = lambda kind, name: mujoco.mj_name2id(model, kind, name)
    jnt = lambda name: int(model.jnt_qposadr[name2id(mujoco.mjtObj.mjOBJ_JOINT, name)])
    servoed = body.controlled + body.growth_joints
    compiled = Compiled(
        model=model,
        root_qpos=jnt("root"),
        control_qpos=np.array([jnt(j.name) for j in body.controlled], dtype=int),
        growth_qpos=np.array([jnt(j.name) for j in body.growth_joints], dtype=int),
        n_controls=body.n_controls,
        link_bodies=np.array([name2id(mujoco.mjtObj.mjOBJ_BODY, l.name) for l in body.links]),
        link_geoms=np.array([name2id(mujoco.mjtObj.mjOBJ_GEOM, f"{l.name}_box") for l in body.links]),
        front_site=name2id(mujoco.mjtObj.mjOBJ_SITE, "front"),
        joint_ids=np.array([name2id(mujoco.mjtObj.mjOBJ_JOINT, j.name) for j in servoed], dtype=int),
        unit_gainprm=model.actuator_gainprm.copy(),
        unit_biasprm=model.actuator_biasprm.copy(),
        unit_forcerange=model.actuator_forcerange.copy(),
        compiled_height=body.start_height,
        compiled_center=model.stat.center.copy(),
        scratch=mujoco.MjData(model),
    )
    pose(compiled, body, config)
    return compiled
