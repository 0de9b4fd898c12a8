"""Engine-neutral description of a robot body.

A body is plain data: a tree of box-shaped links joined by one-degree-of-freedom joints,
every frame aligned with the world axes at zero joint positions (no rotations), so that
each backend (MuJoCo, pybullet, DART, ...) can compile it with its own builder.

Conventions:

- Link frame origin = the anchor of the joint that connects the link to its parent, given
  in the parent's frame (``Link.origin``). The root link's origin is (0, 0, 0): backends
  start the root at x = y = 0, z = ``Body.start_height``.
- ``Link.center`` is the box centre in the link's own frame; ``Link.size`` its full extents.
- ``Joint.axis`` is a unit vector in the parent frame (= the child frame at zero).
- A joint whose ``role`` is ``"control"`` is driven by the learner's controller (one
  controller output each, in ``Body.controlled`` order); a ``"growth"`` joint is held by a
  position servo at its growth setpoint, :meth:`Body.setpoint` (``Body.setpoints`` names
  the joints that have their own; every other growth joint is held at ``Body.extension``).
- Links collide with the ground only, never with each other.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal, Mapping

import numpy as np

Vec3 = tuple[float, float, float]

#: How a backend treats a link's moments of inertia (its ``sim.inertia``): ``given``, as the
#: body gives them, even when they break the triangle inequality (no rigid body has such
#: moments, the authors' scenes store them, and ODE, pybullet and DART step them as they are);
#: ``balanced``, each link whose moments break it gets their mean on every axis (MuJoCo's
#: compiler, ``balanceinertia``, the only way it compiles them); ``auto``, the engine's own way.
INERTIA_CHOICES = ("auto", "given", "balanced")


def obeys_triangle(moments) -> bool:
    """Whether principal moments can be a rigid body's: none larger than the other two together."""
    a, b, c = (float(m) for m in moments)
    return a <= b + c and b <= a + c and c <= a + b


def balanced_moments(moments) -> Vec3:
    """MuJoCo's compiler rule (``balanceinertia``): moments that break the triangle inequality
    become their mean on every axis; valid ones are returned as they are."""
    a, b, c = (float(m) for m in moments)
    if obeys_triangle((a, b, c)):
        return (a, b, c)
    mean = (a + b + c) / 3.0
    return (mean, mean, mean)


@dataclass(frozen=True)
class Joint:
    """A one-degree-of-freedom actuated joint with a position servo.

    It joins a link to its parent at the link's ``origin``; at position 0 the child's frame is
    the parent's, moved by ``origin``.

    Attributes:
        name: Unique within the body (a controlled joint's name labels its controller column).
        kind: ``"revolute"`` turns about ``axis`` (positions in rad); ``"prismatic"`` slides
            along it (positions in m).
        axis: A unit vector in the parent's frame (the child's at zero pose), any direction.
        lower: The lowest position (rad or m).
        upper: The highest position (rad or m).
        max_effort: The servo's cap: N m (revolute) or N (prismatic).
        role: ``"control"``: driven by the controller, one output each, in
            ``Body.controlled`` order; ``"growth"``: held at its growth setpoint
            (``Body.setpoint``), no controller output.
        max_velocity: The servo's velocity cap (rad/s or m/s); the V-REP servo law clips to it.
        target_lower: The lowest controller target, if narrower than the joint's range (the
            authors' joints are free to turn a whole circle; their targets stay within +-90 deg).
        target_upper: The highest controller target, likewise.
    """

    name: str
    kind: Literal["revolute", "prismatic"]
    axis: Vec3
    lower: float
    upper: float
    max_effort: float
    role: Literal["control", "growth"] = "control"
    max_velocity: float = float("inf")
    target_lower: float | None = None
    target_upper: float | None = None

    @property
    def target_range(self) -> tuple[float, float]:
        """(lowest, highest) target: ``target_lower``/``target_upper``, else the joint's range."""
        lo = self.lower if self.target_lower is None else self.target_lower
        hi = self.upper if self.target_upper is None else self.target_upper
        return lo, hi


@dataclass(frozen=True)
class Link:
    """A rigid box; ``joint`` joins it to its parent.

    Attributes:
        name: Unique within the body.
        parent: The parent link's name (listed before this link); None only for the root,
            ``Body.links[0]``, a free-floating base.
        origin: Where ``joint`` anchors this link, in the parent's frame (m): this link's frame
            origin. The root's is (0, 0, 0): it starts at x = y = 0, z = ``Body.start_height``.
        size: The box's full extents along x, y, z (m).
        center: The box's centre in this link's frame (m).
        mass: kg.
        joint: The joint to the parent; None only for the root.
        inertia: Principal moments of inertia (kg m^2) about the box centre, along the link's
            axes; None means a solid box of ``mass`` and ``size``.
    """

    name: str
    parent: str | None
    origin: Vec3
    size: Vec3
    center: Vec3
    mass: float
    joint: Joint | None = None
    inertia: Vec3 | None = None

    def box_inertia(self) -> Vec3:
        """The moments of a solid box of this link's mass and size (kg m^2)."""
        x, y, z = self.size
        m = self.mass / 12.0
        return (m * (y * y + z * z), m * (x * x + z * z), m * (x * x + y * y))

    def principal_inertia(self) -> Vec3:
        """``inertia`` if given, else the solid box's moments."""
        return self.inertia if self.inertia is not None else self.box_inertia()

    def balanced(self) -> "Link":
        """This link with :func:`balanced_moments` of its explicit moments (itself if it has
        none, or if they obey the triangle inequality)."""
        if self.inertia is None or obeys_triangle(self.inertia):
            return self
        return replace(self, inertia=balanced_moments(self.inertia))


@dataclass(frozen=True)
class Body:
    """A whole robot at one growth stage.

    ``links`` lists parents before children; ``links[0]`` is the root. Backends always start
    the root at x = y = 0. Growth joints start at and are held at their setpoints (m, or rad
    for a revolute growth joint): ``setpoints`` maps a growth joint's name to its own;
    ``extension`` is that of every growth joint not in ``setpoints`` (a body whose growth
    joints all move alike, as the legged family's, needs only ``extension``).

    Attributes:
        name: The body's name (part of its identity, ``key()``).
        links: Every link, parents before children; ``links[0]`` is the root.
        start_height: The root's start z (m), already raised by the growth (the lowest point
            of the body should start just above the ground, z = 0).
        extension: The setpoint of every growth joint not named in ``setpoints``.
        front: The point whose forward displacement is the fitness, in the root's frame (m).
        stage: The growth stage this body was built for, in [0, 1].
        friction: The robot's sliding friction coefficient (against the ground).
        front_x0: The front point's start x in the robot's own world frame (the authors'
            scenes put the head at x = 0.16 m for every robot): fitness ``head_x`` is
            ``front_x0`` plus the forward displacement.
        params: Free-form facts about the body (not compared, not compiled), e.g. the legged
            family's ``leg_length``.
        setpoints: A growth joint's name -> its own setpoint (m or rad); a name that is not
            a growth joint is refused (``ValueError``).
    """

    name: str
    links: tuple[Link, ...]
    start_height: float
    extension: float
    front: Vec3
    stage: float = 0.0
    friction: float = 1.0
    front_x0: float = 0.0
    params: dict = field(default_factory=dict, compare=False, hash=False)
    setpoints: Mapping[str, float] = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        growth = {j.name for j in self.growth_joints}
        unknown = sorted(set(self.setpoints) - growth)
        if unknown:
            raise ValueError(f"Body {self.name}: setpoints for {unknown}, which are not growth joints")

    @property
    def root(self) -> Link:
        """The root link, ``links[0]``."""
        return self.links[0]

    def balanced(self) -> "Body":
        """This body with every link :meth:`Link.balanced` (``sim.inertia=balanced``)."""
        links = tuple(link.balanced() for link in self.links)
        return self if links == tuple(self.links) else replace(self, links=links)

    @property
    def joints(self) -> list[tuple[Link, Joint]]:
        """(child link, joint) pairs in link order."""
        return [(link, link.joint) for link in self.links if link.joint is not None]

    @property
    def controlled(self) -> list[Joint]:
        """The joints driven by the controller, in controller-output order."""
        return [j for _, j in self.joints if j.role == "control"]

    @property
    def growth_joints(self) -> list[Joint]:
        """The joints held at their growth setpoints, in link order."""
        return [j for _, j in self.joints if j.role == "growth"]

    def setpoint(self, joint: Joint | str) -> float:
        """The position growth joint ``joint`` (or its name) starts at and is held at."""
        name = joint if isinstance(joint, str) else joint.name
        return float(self.setpoints.get(name, self.extension))

    @property
    def growth_setpoints(self) -> list[float]:
        """Every growth joint's setpoint, in :attr:`growth_joints` order (what backends hold)."""
        return [self.setpoint(j) for j in self.growth_joints]

    @property
    def n_controls(self) -> int:
        """The number of controlled joints: the controller's outputs."""
        return len(self.controlled)

    @property
    def total_mass(self) -> float:
        """The sum of the links' masses (kg)."""
        return float(sum(link.mass for link in self.links))

    def link(self, name: str) -> Link:
        """The link named ``name`` (``KeyError`` if there is none)."""
        for link in self.links:
            if link.name == name:
                return link
        raise KeyError(name)

    def control_ranges(self) -> tuple[np.ndarray, np.ndarray]:
        """Lowest and highest targets of the controlled joints (``Joint.target_range``), as arrays."""
        lo = np.array([j.target_range[0] for j in self.controlled], dtype=float)
        hi = np.array([j.target_range[1] for j in self.controlled], dtype=float)
        return lo, hi

    def targets_from_unit(self, unit: np.ndarray) -> np.ndarray:
        """Map controller outputs in [0, 1] (last axis = controlled joints) to joint targets.

        o = 0 gives the lowest target, o = 1 the highest, linearly in between (the authors'
        code maps the unsigned sigmoid onto [-90, +90] degrees this way).
        """
        lo, hi = self.control_ranges()
        return lo + np.clip(unit, 0.0, 1.0) * (hi - lo)

    def key(self) -> tuple:
        """A hashable identity of the whole body, its start state included."""
        return (self.name, self.links, self.start_height, self.extension, self.front, self.friction, self.front_x0,
                tuple(sorted(self.setpoints.items())))

    def structure_key(self, *settable: str) -> tuple:
        """A hashable identity of what a compiled model is built from: ``key()`` without the
        start state (``start_height``, ``extension``, ``setpoints``), which a backend sets per episode.

        ``settable`` names :class:`Joint` fields (e.g. ``"lower"``, ``"upper"``,
        ``"max_effort"``) that the caller writes into its compiled model itself; they are
        left out too, so bodies differing only in them share one model.
        """
        unknown = set(settable) - (set(Joint.__dataclass_fields__) - {"name", "kind", "axis", "role"})
        if unknown:
            raise ValueError(f"structure_key: {sorted(unknown)} are not settable joint fields")
        links = self.links
        if settable:
            blank = dict.fromkeys(settable)
            # Every other Joint field stays in the key: replace() keeps them as they are.
            links = tuple(link if link.joint is None else replace(link, joint=replace(link.joint, **blank))
                          for link in links)
        return (self.name, links, self.front, self.friction, self.front_x0)
