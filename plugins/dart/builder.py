"""Compile an engine-neutral :class:`~morphdev.body.Body` into a dartpy world.

The skeleton is built programmatically (``create*JointAndBodyNodePair``) rather than from a
generated URDF: DART's URDF loader leaves position limits unenforced, and building it here
keeps every frame, inertia, limit and actuator under our control.

Frames follow the body's conventions one to one: a link's frame sits at its joint anchor
(``Link.origin`` in the parent frame, ``T_ParentBodyToJoint``; the child side is the
identity), axis-aligned at zero pose; the box shape and the centre of mass are offset by
``Link.center``; the inertia is the link's principal moments about that centre. The
ground is a second, welded skeleton: a large box whose top face is z = 0. The robot's own
self-collision check stays off, so the only contacts are robot-vs-ground.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import dartpy as dart
import numpy as np

from morphdev.body import Body, Link

GROUND_SIZE = (200.0, 200.0, 1.0)  # m; its top face is the plane z = 0
#: Joint fields :func:`pose` sets on a built world (left out of its cache key).
SETTABLE = ("lower", "upper", "target_lower", "target_upper", "max_effort")


@dataclass
class CompiledBody:
    """A world holding one robot, with the index maps the stepping loop needs.

    One world serves every body of the same structure: the limits, caps and start state
    below (and on the skeleton's joints) are those of ``posed``, the last body given to
    :func:`pose`.
    """

    world: dart.simulation.World
    robot: dart.dynamics.Skeleton
    nodes: list  # BodyNode per link, in body.links order
    control_dofs: np.ndarray  # skeleton dof index of each controlled joint (controller order)
    growth_dofs: np.ndarray  # skeleton dof index of each growth joint
    joint_dofs: np.ndarray  # dof index of every 1-dof joint, link order (after the 6 root dofs)
    max_effort: np.ndarray  # [n_dofs] the servo cap of each dof (0 for the free root)
    max_velocity: np.ndarray  # [n_dofs] the servo's velocity cap (Joint.max_velocity; inf for the root)
    joint_lower: np.ndarray  # position limits of the joint_dofs, same order
    joint_upper: np.ndarray
    control_lower: np.ndarray  # target range of each controlled joint (controller order)
    control_upper: np.ndarray
    q0: np.ndarray  # start positions [n_dofs]
    centers: np.ndarray  # [L, 3] box centre of each link in its own frame
    joints: list = field(default_factory=list)  # the DART joint of each body.links[1:]
    posed: tuple | None = None  # body.key() of the body the world holds


def link_inertia(link: Link) -> dart.dynamics.Inertia:
    """The link's mass and principal moments (``Link.principal_inertia()``: its explicit
    ``inertia`` or the solid box's) about the box centre, axes along the link frame's."""
    moment = np.diag(np.asarray(link.principal_inertia(), dtype=float))
    return dart.dynamics.Inertia(float(link.mass), np.asarray(link.center, dtype=float), moment)


def _translation(v) -> dart.math.Isometry3:
    iso = dart.math.Isometry3()
    iso.set_identity()
    iso.set_translation(np.asarray(v, dtype=float))
    return iso


def _add_box(node, link: Link, friction: float) -> None:
    shape = node.createShapeNode(dart.dynamics.BoxShape(np.asarray(link.size, dtype=float)))
    shape.setRelativeTranslation(np.asarray(link.center, dtype=float))
    shape.createVisualAspect()
    shape.createCollisionAspect()
    dyn = shape.createDynamicsAspect()
    dyn.setFrictionCoeff(friction)
    dyn.setRestitutionCoeff(0.0)


def _ground(friction: float) -> dart.dynamics.Skeleton:
    ground = dart.dynamics.Skeleton("ground")
    _, node = ground.createWeldJointAndBodyNodePair()
    shape = node.createShapeNode(dart.dynamics.BoxShape(np.asarray(GROUND_SIZE)))
    shape.setRelativeTranslation(np.array([0.0, 0.0, -GROUND_SIZE[2] / 2]))
    shape.createCollisionAspect()
    dyn = shape.createDynamicsAspect()
    dyn.setFrictionCoeff(friction)
    dyn.setRestitutionCoeff(0.0)
    ground.setMobile(False)
    return ground


def _collision_detector(name: str):
    factories = {
        "fcl": dart.collision.FCLCollisionDetector,
        "bullet": dart.collision.BulletCollisionDetector,
        "ode": dart.collision.OdeCollisionDetector,
        "dart": dart.collision.DARTCollisionDetector,
    }
    return factories[name]()


def compile_body(body: Body, physics_dt: float, collision_detector: str, balanced: bool = False) -> CompiledBody:
    """Build the world for ``body``: robot skeleton (servo actuators, limits on) + ground;
    ``balanced``: every link's moments as :meth:`~morphdev.body.Link.balanced` gives them."""
    robot = dart.dynamics.Skeleton(body.name)
    nodes: dict[str, object] = {}
    order = []
    for link in body.links:
        if link.joint is None:
            joint, node = robot.createFreeJointAndBodyNodePair()
        else:
            parent = nodes[link.parent]
            if link.joint.kind == "revolute":
                joint, node = robot.createRevoluteJointAndBodyNodePair(parent)
            else:
                joint, node = robot.createPrismaticJointAndBodyNodePair(parent)
            joint.setAxis(np.asarray(link.joint.axis, dtype=float))
            joint.setTransformFromParentBodyNode(_translation(link.origin))
            joint.setLimitEnforcement(True)  # at the limits pose() sets
            # A velocity servo: the constraint solver finds the effort (within the cap)
            # that gives the commanded velocity; the position law runs in Python.
            joint.setActuatorType(dart.dynamics.ActuatorType.SERVO)  # capped by pose()
            joint.setDampingCoefficient(0, 0.0)
            joint.setCoulombFriction(0, 0.0)
        joint.setName(link.joint.name if link.joint is not None else "root")
        node.setName(link.name)
        node.setInertia(link_inertia(link.balanced() if balanced else link))
        _add_box(node, link, body.friction)
        nodes[link.name] = node
        order.append(node)
    robot.disableSelfCollisionCheck()

    name_to_dof = {}
    for link in body.links[1:]:
        name_to_dof[link.joint.name] = robot.getJoint(link.joint.name).getIndexInSkeleton(0)
    max_velocity = np.full(robot.getNumDofs(), np.inf)
    for link in body.links[1:]:
        max_velocity[name_to_dof[link.joint.name]] = link.joint.max_velocity

    world = dart.simulation.World()
    world.setGravity(np.array([0.0, 0.0, -9.81]))
    world.setTimeStep(physics_dt)
    world.addSkeleton(robot)
    world.addSkeleton(_ground(body.friction))
    solver = world.getConstraintSolver()
    solver.setCollisionDetector(_collision_detector(collision_detector))
    cb = CompiledBody(
        world=world,
        robot=robot,
        nodes=order,
        control_dofs=np.array([name_to_dof[j.name] for j in body.controlled], dtype=int),
        growth_dofs=np.array([name_to_dof[j.name] for j in body.growth_joints], dtype=int),
        joint_dofs=np.array([name_to_dof[link.joint.name] for link in body.links[1:]], dtype=int),
        max_effort=np.zeros(robot.getNumDofs()),
        max_velocity=max_velocity,
        joint_lower=np.empty(0),
        joint_upper=np.empty(0),
        control_lower=np.empty(0),
        control_upper=np.empty(0),
        q0=np.zeros(robot.getNumDofs()),
        centers=np.array([link.center for link in body.links], dtype=float),
        joints=[robot.getJoint(link.joint.name) for link in body.links[1:]],
    )
    pose(cb, body)
    return cb


def pose(cb: CompiledBody, body: Body) -> None:
    """Set ``body``'s joint limits, servo caps and start positions on ``cb`` (which must
    have its structure, ``body.structure_key(*SETTABLE)``).

    DART reads the limits and caps from the joints at every step, so a world built for
    another stage and set here steps as one built for ``body`` (tested within the
    backend's tolerance).
    """
    links = body.links[1:]
    for joint, link in zip(cb.joints, links):
        joint.setPositionLowerLimit(0, link.joint.lower)
        joint.setPositionUpperLimit(0, link.joint.upper)
        joint.setForceLowerLimit(0, -link.joint.max_effort)
        joint.setForceUpperLimit(0, link.joint.max_effort)
    cb.max_effort[cb.joint_dofs] = [link.joint.max_effort for link in links]
    cb.joint_lower = np.array([link.joint.lower for link in links], dtype=float)
    cb.joint_upper = np.array([link.joint.upper for link in links], dtype=float)
    cb.control_lower = np.array([j.target_range[0] for j in body.controlled], dtype=float)
    cb.control_upper = np.array([j.target_range[1] for j in body.controlled], dtype=float)
    q0 = np.zeros(cb.robot.getNumDofs())
    # Free joint coordinates are [rotation vector, translation]: root at start height.
    q0[3:6] = np.asarray(body.root.origin, dtype=float)
    q0[5] = body.start_height
    q0[cb.growth_dofs] = body.growth_setpoints
    cb.q0 = q0
    cb.posed = body.key()
