"""The URDF the pybullet backend loads for a body, with what it sets after loading.

The file is ``body_to_urdf(body, loadable=True)`` as :func:`~.model.load` loads it, plus a
comment after the XML declaration that states every setting a URDF cannot carry, with its
value, in the calls the backend makes:

- the world (time step, gravity, solver, the ground plane and its friction);
- the load itself (base position, ``URDF_USE_INERTIA_FROM_FILE``);
- ``changeDynamics`` on every link (no damping, the body's friction, no restitution), and the
  principal moments of each link whose own moments pybullet's importer would zero
  (:func:`~.urdf.bullet_accepts`): the file has its solid box's moments there, the backend
  sets the link's own right after loading; each such link is one line
  ``inertia <link> <Ixx> <Iyy> <Izz>`` (every number exact), which a program can read;
- the start pose (each growth joint at its own setpoint, ``body.setpoint(joint)``, which is
  also its servo target) and the servo law's motor command (V-REP or PD gains, caps, targets);
- the episode's timing and the controller's joint order.

Following it step by step gives the backend's episode bit for bit (tested).
"""
from __future__ import annotations

import math

from morphdev.body import Body
from morphdev.episode import EpisodeConfig

from .config import PybulletConfig
from .urdf import body_to_urdf, bullet_accepts

_DECLARATION = '<?xml version="1.0"?>\n'


def _servo(body: Body, config: PybulletConfig, pd_gains: tuple[float, float]) -> list[str]:
    if config.servo == "vrep":
        uncapped = [j.name for _, j in body.joints if not math.isfinite(j.max_velocity)]
        return [
            "Servo (V-REP law), each control step for every servoed joint: setJointMotorControl2(uid, joint,",
            "  POSITION_CONTROL, targetPosition=<target>, targetVelocity=0, force=<the joint's limit effort>,",
            f"  positionGain={config.servo_p!r}, velocityGain=1, maxVelocity=<the joint's limit velocity>)",
        ] + ([f"  without maxVelocity (no cap) for: {', '.join(uncapped)}."] if uncapped else [])
    rev, pri = pd_gains
    return [
        "Servo (PD), each control step: setJointMotorControlArray(uid, joints, POSITION_CONTROL,",
        "  targetPositions=<targets>, targetVelocities=0, forces=<the joints' limit efforts>,",
        f"  positionGains={rev!r} (revolute) or {pri!r} (prismatic), velocityGains={config.velocity_gain!r})",
    ]


def _comment(body: Body, config: PybulletConfig, episode: EpisodeConfig, pd_gains: tuple[float, float],
             source: str | None) -> str:
    ox, oy, _ = body.root.origin
    growth = ", ".join(f"{j.name} {body.setpoint(j)!r}" for j in body.growth_joints) or "none"
    lines = [
        f"morphdev export: {body.name} at stage {body.stage:g}, servo={config.servo}, pybullet"
        + (f", from: {source}" if source else "") + ".",
        "The URDF the pybullet backend loads; it then sets what a URDF cannot say:",
        f"World: setTimeStep({episode.physics_dt!r}), setGravity(0, 0, {-config.gravity!r}),",
        f"  setPhysicsEngineParameter(numSolverIterations={config.solver_iterations},"
        f" solverResidualThreshold={config.solver_residual_threshold!r}, deterministicOverlappingPairs=1);",
        f"  ground: createMultiBody(0, createCollisionShape(GEOM_PLANE)), changeDynamics(ground, -1,"
        f" lateralFriction={config.ground_friction!r}, restitution=0).",
        f"Load: loadURDF(<this file>, basePosition=({ox!r}, {oy!r}, {body.start_height!r}),"
        " flags=URDF_USE_INERTIA_FROM_FILE).",
        "Every link (-1 and each joint's child): changeDynamics(uid, link, linearDamping=0, angularDamping=0,",
        f"  jointDamping=0, lateralFriction={body.friction!r}, restitution=0).",
    ]
    replaced = [link for link in body.links if not bullet_accepts(link.principal_inertia())]
    if replaced:
        lines += [
            "Moments the importer would zero (this file has the solid box's there); then, per line",
            "  inertia <link> <Ixx> <Iyy> <Izz>: changeDynamics(uid, <link>, localInertiaDiagonal=(Ixx, Iyy, Izz)):",
        ]
        lines += [f"inertia {link.name} " + " ".join(repr(float(i)) for i in link.principal_inertia())
                  for link in replaced]
    lines += [
        "Start: resetJointState to 0 for the controlled joints, and each growth joint to its setpoint (m):",
        f"  {growth}; a growth joint's servo target is its setpoint throughout.",
        *_servo(body, config, pd_gains),
        f"Episode: {episode.control_steps} control steps; each sets the controlled joints' targets (rad, in this order:",
        f"  {', '.join(j.name for j in body.controlled)}) and then calls stepSimulation {episode.substeps} times.",
        f"Fitness point: {tuple(float(c) for c in body.front)!r} in the root link's frame;"
        f" head_x fitness = {body.front_x0!r} + its x displacement (m).",
    ]
    # An XML comment may not contain "--".
    return "<!--\n" + "\n".join(lines).replace("--", "- -") + "\n-->\n"


def to_urdf(body: Body, config: PybulletConfig, episode: EpisodeConfig, pd_gains: tuple[float, float],
            source: str | None = None) -> str:
    """The URDF the backend loads for ``body``, with the comment (module docstring).

    ``pd_gains`` are the PD servo's revolute and prismatic positionGains the simulator
    derived; ``source``, e.g. the command that asked for the file, is named in the comment.
    """
    urdf = body_to_urdf(body, loadable=True)
    assert urdf.startswith(_DECLARATION)
    return _DECLARATION + _comment(body, config, episode, pd_gains, source) + urdf[len(_DECLARATION):]
