"""The ODE backend: ODE 0.16 (the system's ``libode``, double precision) through ctypes.

The model is the authors' V-REP scenes' engine with V-REP's settings
(:class:`~.config.OdeConfig`): every link one box body with the link's mass and principal
moments as given (``Link.principal_inertia()``: the scenes' per-unit-mass moments, which ODE
accepts), every revolute joint a hinge and every prismatic joint a slider, all without stops
(the scenes' ranges span 2 pi), contacts robot-vs-floor only (each link box against a plane,
``dCollide``, soft ERP | soft CFM | Approx1), ``dWorldQuickStep`` with 100 iterations.

Frames (``morphdev.body``): at zero pose every link frame is aligned with the world, its
origin the joint anchor given in the parent's frame; the root starts at x = y = 0, z =
``start_height``. An ODE body's position is its centre of mass, so each body sits at its
box's centre (``Link.center`` in the link frame) and carries its box geom without offset.
Joints are attached as V-REP's ODE plugin attaches them, (parent, child) about the joint's
axis reversed: ODE measures body 1 against body 2, so a hinge's angle and a slider's
position are the child's against the parent about (along) the joint's own axis, 0 at zero pose.

Servo (V-REP's: its motor is ODE's own velocity motor): before every physics step each
joint's motor gets ``dParamVel = clip(servo_p / dt * (target - q), +-Joint.max_velocity)``
with ``dParamFMax = Joint.max_effort``; controlled joints' targets (clipped to their target
range) are held for a whole control step, growth joints aim at their setpoints
(``body.growth_setpoints``, or a :class:`GrowthPlan`'s per control step).

Episodes: each builds a fresh world (bodies, joints, geoms: ~0.2 ms, against ~100 ms of
stepping) and seeds ODE's random generator (``dRandSetSeed``: QuickStep reorders its rows
at random), so an episode depends on nothing but its inputs: the same controls give the same
bits, in a batch, after other bodies, on another instance or in another process.
"""
from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass

import numpy as np

from morphdev.body import Body
from morphdev.episode import EpisodeConfig
from morphdev.simulator import (BatchResult, GrowthPlan, JointProbe, Policy, Simulator, Trajectory, padded_path,
                                wants_root_path)

from . import binding as B
from .config import OdeConfig

# Every link position beyond this (m) means the state has blown up (checked each control step).
MAX_COORDINATE = 1.0e3
# rad/s: no link turns this fast unless the state is blowing up (the servos' cap is 2 pi).
MAX_ANGULAR_SPEED = 1.0e3
# Precomputed models (pure Python data, one per body) kept per simulator, oldest dropped first.
CACHED_BODIES = 16


# -- small rotation helpers (quaternions w, x, y, z) ------------------------------------------
def _qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def _qrot(q, v):
    """``v`` rotated by the unit quaternion ``q`` (plain floats: this runs per link per episode)."""
    w, x, y, z = q
    vx, vy, vz = v
    if w == 1.0:
        return (float(vx), float(vy), float(vz))
    # v + 2 u x (u x v + w v), u = (x, y, z)
    cx, cy, cz = y * vz - z * vy + w * vx, z * vx - x * vz + w * vy, x * vy - y * vx + w * vz
    return (vx + 2.0 * (y * cz - z * cy), vy + 2.0 * (z * cx - x * cz), vz + 2.0 * (x * cy - y * cx))


def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _qaxis(axis, angle):
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    s = math.sin(angle / 2.0)
    return (math.cos(angle / 2.0), a[0] * s, a[1] * s, a[2] * s)


IDENTITY = (1.0, 0.0, 0.0, 0.0)


@dataclass
class _Model:
    """What a world is built from, per body (no ODE objects: those live one episode)."""

    body: Body
    parent: list  # link index of each link's parent (-1 for the root)
    links: list  # (mass, (I1, I2, I3), (sx, sy, sz), centre in the link frame)
    joints: list  # per non-root link (link index, parent index, Joint), in link order
    control: list  # index into joints of each controlled joint, Body.controlled order
    growth: list  # ... of each growth joint, Body.growth_joints order
    lo: list  # controlled joints' target range
    hi: list
    front: tuple  # the front point relative to the root's box centre (root frame)
    contacts: object  # dContact array [links * max_contacts], surfaces filled in
    joint_index: dict  # joint name -> index into joints


class _World:
    """One episode's ODE objects; :meth:`destroy` frees them all."""

    __slots__ = ("lib", "world", "space", "plane", "group", "bodies", "geoms", "joints")

    def destroy(self) -> None:
        lib = self.lib
        lib.dJointGroupDestroy(self.group)
        lib.dSpaceDestroy(self.space)  # and the geoms in it
        lib.dWorldDestroy(self.world)  # and its bodies and joints


class OdeSimulator(Simulator):
    """Backend ``sim=ode``: see the module docstring and docs/backends.md, "ODE"."""

    native_batch = False  # one episode at a time; parallelism comes from worker processes
    lifetime_growth = True  # growth joints follow a GrowthPlan within the episode
    #: The root body's frame after every control step: episode.fall.
    reports_root_path = True
    #: A fresh world and a fixed dRandSetSeed per episode: same controls, same bits (measured:
    #: in one batch, after other bodies, on a new instance, plans against no plan).
    deterministic = "bitwise"
    #: The suite's own 2 %: ODE's motor row is a velocity constraint, met to QuickStep's
    #: precision (measured: the revolute rig slews within 0.012 % of 2 pi rad/s).
    servo_slew_rtol = 0.02
    #: The suite's own 0.25 mm: standing 3 s the growth joints stay within 0.017 mm.
    servo_sag_prismatic_tol = 0.0
    #: The suite's own 3 mm: a leg lags its ramp by at most 1.9 mm (the law's v = 20 e
    #: trails a 0.025 m/s ramp by 1.25 mm, plus the load).
    growth_ramp_tol = 0.003

    def __init__(self, config: OdeConfig | None = None, episode: EpisodeConfig | None = None):
        super().__init__(config or OdeConfig(), episode or EpisodeConfig())
        self._lib = B.load()  # OdeMissing (one line: what to install) without ODE
        self._models: dict[tuple, _Model] = {}
        self._last: tuple = (None, None)
        self.compiles = 0  # models prepared by this simulator

    # -- models ------------------------------------------------------------------------------
    def _model(self, body: Body) -> _Model:
        if body is self._last[0]:
            return self._last[1]
        key = body.key()
        m = self._models.get(key)
        if m is None:
            while len(self._models) >= CACHED_BODIES:
                self._models.pop(next(iter(self._models)))
            m = self._models[key] = self._prepare(body)
            self.compiles += 1
        self._last = (body, m)
        return m

    def _prepare(self, body: Body) -> _Model:
        names = {link.name: i for i, link in enumerate(body.links)}
        parent, links, joints = [], [], []
        for i, link in enumerate(body.links):
            if i == 0:
                if link.joint is not None or link.parent is not None:
                    raise ValueError(f"{body.name}: the root link {link.name} has a parent or a joint")
                parent.append(-1)
            else:
                if link.joint is None or link.parent not in names or names[link.parent] >= i:
                    raise ValueError(f"{body.name}: link {link.name} needs a joint and a parent listed before it")
                parent.append(names[link.parent])
                joints.append((i, names[link.parent], link.joint))
            own = link.balanced() if self.config.inertia == "balanced" else link
            moments = tuple(float(v) for v in own.principal_inertia())
            # ODE aborts the process (an assertion in dBodySetMass) on these: refuse them here.
            if not (link.mass > 0 and all(v > 0 and math.isfinite(v) for v in moments)):
                raise ValueError(f"{body.name}: link {link.name}: ODE needs a positive mass and positive moments "
                                 f"(mass {link.mass}, moments {moments})")
            links.append((float(link.mass), moments,
                          tuple(float(v) for v in link.size), tuple(float(v) for v in link.center)))
        index = {j.name: k for k, (_, _, j) in enumerate(joints)}
        control = [index[j.name] for j in body.controlled]
        growth = [index[j.name] for j in body.growth_joints]
        lo, hi = body.control_ranges()
        c = self.config
        n = len(links) * c.max_contacts
        contacts = (B.dContact * n)()
        mode = B.dContactSoftERP | B.dContactSoftCFM | (B.dContactApprox1 if c.contact_approx1 else 0)
        mu = float(body.friction) * c.ground_friction
        for k in range(n):
            s = contacts[k].surface
            s.mode, s.mu, s.soft_erp, s.soft_cfm = mode, mu, c.contact_erp, c.contact_cfm
        front = tuple(np.asarray(body.front, dtype=float) - np.asarray(body.root.center, dtype=float))
        return _Model(body, parent, links, joints, control, growth, lo.tolist(), hi.tolist(), front, contacts, index)

    # -- building one episode's world ----------------------------------------------------------
    @staticmethod
    def _pose(m: _Model, height: float, q: list) -> tuple[list, list, list]:
        """Box centres, orientations and frame origins of every link with the root at ``height`` and joint
        k at ``q[k]`` (m or rad), the root unrotated (the body's start pose)."""
        body = m.body
        origins = [(0.0, 0.0, float(height))]
        quats = [IDENTITY]
        for k, (i, p, joint) in enumerate(m.joints):
            o = _add(origins[p], _qrot(quats[p], body.links[i].origin))
            r = quats[p]
            if q[k]:
                if joint.kind == "prismatic":
                    a = joint.axis
                    o = _add(o, _qrot(r, (a[0] * q[k], a[1] * q[k], a[2] * q[k])))
                else:
                    r = _qmul(r, _qaxis(joint.axis, q[k]))
            origins.append(o)
            quats.append(r)
        centres = [_add(o, _qrot(r, link[3])) for o, r, link in zip(origins, quats, m.links)]
        return centres, quats, origins

    def _build(self, m: _Model, height: float, growth_start) -> _World:
        """A fresh world holding ``m``'s body at its start: zero pose first (so that every
        joint's zero is the body's zero pose), then the growth joints moved to ``growth_start``."""
        B.load()  # ODE's per-thread data, if this thread is not the one that built the simulator
        lib, c = self._lib, self.config
        lib.dRandSetSeed(c.seed)
        w = _World()
        w.lib = lib
        world = w.world = lib.dWorldCreate()
        lib.dWorldSetGravity(world, 0.0, 0.0, -c.gravity)
        lib.dWorldSetERP(world, c.erp)
        lib.dWorldSetCFM(world, c.cfm)
        lib.dWorldSetQuickStepNumIterations(world, c.iterations)
        lib.dWorldSetQuickStepW(world, c.over_relaxation)
        lib.dWorldSetContactSurfaceLayer(world, c.contact_surface_layer)
        if c.max_angular_speed > 0.0:  # before the bodies: each takes the world's at creation
            lib.dWorldSetMaxAngularSpeed(world, c.max_angular_speed)
        w.space = lib.dSimpleSpaceCreate(None)
        w.plane = lib.dCreatePlane(w.space, 0.0, 0.0, 1.0, 0.0)
        w.group = lib.dJointGroupCreate(0)
        centres, _, origins = self._pose(m, height, [0.0] * len(m.joints))
        mass = B.dMass()
        w.bodies, w.geoms = [], []
        for (kg, inertia, size, _), x in zip(m.links, centres):
            b = lib.dBodyCreate(world)
            lib.dMassSetZero(ctypes.byref(mass))
            lib.dMassSetParameters(ctypes.byref(mass), kg, 0.0, 0.0, 0.0, *inertia, 0.0, 0.0, 0.0)
            lib.dBodySetMass(b, ctypes.byref(mass))
            lib.dBodySetPosition(b, *x)
            g = lib.dCreateBox(w.space, *size)
            lib.dGeomSetBody(g, b)
            w.bodies.append(b)
            w.geoms.append(g)
        w.joints = []
        limits = c.joint_limits
        for i, p, joint in m.joints:
            # Frames are aligned with the world at zero pose. Attached as V-REP's ODE plugin
            # attaches its joints: (parent, child), about the joint's axis reversed; ODE
            # measures body 1 against body 2, so the position is the child's against the
            # parent about (along) the joint's own axis.
            anchor, axis = origins[i], tuple(-float(a) for a in joint.axis)
            if joint.kind == "revolute":
                j = lib.dJointCreateHinge(world, None)
                lib.dJointAttach(j, w.bodies[p], w.bodies[i])
                lib.dJointSetHingeAnchor(j, *anchor)
                lib.dJointSetHingeAxis(j, *axis)
                setp = lib.dJointSetHingeParam
                # ODE's hinge stops live within +-pi; a range reaching it needs none.
                lo = joint.lower if joint.lower > -math.pi else None
                hi = joint.upper if joint.upper < math.pi else None
            else:
                j = lib.dJointCreateSlider(world, None)
                lib.dJointAttach(j, w.bodies[p], w.bodies[i])
                lib.dJointSetSliderAxis(j, *axis)
                setp = lib.dJointSetSliderParam
                lo, hi = joint.lower, joint.upper
            setp(j, B.dParamFMax, float(joint.max_effort))
            setp(j, B.dParamVel, 0.0)
            if limits:
                if lo is not None and math.isfinite(lo):
                    setp(j, B.dParamLoStop, float(lo))
                if hi is not None and math.isfinite(hi):
                    setp(j, B.dParamHiStop, float(hi))
            w.joints.append(j)
        if any(growth_start):
            q = [0.0] * len(m.joints)
            for k, v in zip(m.growth, growth_start):
                q[k] = float(v)
            centres, quats, _ = self._pose(m, height, q)
            for b, x, r in zip(w.bodies, centres, quats):
                lib.dBodySetPosition(b, *x)
                lib.dBodySetQuaternion(b, B.dQuaternion(*r))
        return w

    # -- reading the state ----------------------------------------------------------------------
    def _front(self, w: _World, m: _Model) -> np.ndarray:
        out = B.dVector3()
        self._lib.dBodyGetRelPointPos(w.bodies[0], *m.front, out)
        return np.array(out[:3])

    def _root_frame(self, w: _World, m: _Model) -> list[float]:
        """The root link's frame: position and (w, x, y, z) orientation (ODE's body sits at
        the root box's centre, its quaternion is (w, x, y, z))."""
        out = B.dVector3()
        cx, cy, cz = m.body.root.center
        self._lib.dBodyGetRelPointPos(w.bodies[0], -cx, -cy, -cz, out)
        return [*out[:3], *self._lib.dBodyGetQuaternion(w.bodies[0])[:4]]

    def _positions(self, w: _World, m: _Model) -> list:
        """Every joint's position (rad or m), in ``m.joints`` order."""
        lib = self._lib
        return [lib.dJointGetHingeAngle(j) if joint.kind == "revolute" else lib.dJointGetSliderPosition(j)
                for j, (_, _, joint) in zip(w.joints, m.joints)]

    def _blown_up(self, w: _World) -> bool:
        """A link beyond MAX_COORDINATE or turning faster than MAX_ANGULAR_SPEED, the root
        faster than ``max_speed``, or anything non-finite (``not <`` is also true for NaN)."""
        lib = self._lib
        for b in w.bodies:
            p, a = lib.dBodyGetPosition(b), lib.dBodyGetAngularVel(b)
            if not (abs(p[0]) < MAX_COORDINATE and abs(p[1]) < MAX_COORDINATE and abs(p[2]) < MAX_COORDINATE
                    and a[0] * a[0] + a[1] * a[1] + a[2] * a[2] < MAX_ANGULAR_SPEED ** 2):
                return True
        v = lib.dBodyGetLinearVel(w.bodies[0])
        return not (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] < self.config.max_speed ** 2)

    # -- one episode ------------------------------------------------------------------------------
    def _episode(self, body: Body, targets_at, growth: GrowthPlan | None = None, on_control=None,
                 on_physics=None, setup=None, before_physics=None) -> tuple[np.ndarray, np.ndarray, bool]:
        """One episode; ``targets_at(k, obs)`` gives control step k's targets (obs: the
        controlled joints' positions then). ``growth``: a one-episode plan. ``setup(w, m)``
        runs once the world is built, ``on_control(w, m)`` at the start pose and after every
        control step, ``before_physics(w, m)`` right before and ``on_physics(w, m)`` right
        after every physics step. Returns (front start, front end, unstable); never raises
        on a blow-up."""
        m = self._model(body)
        if growth is None:
            height, gstart, setpoints = body.start_height, body.growth_setpoints, None
        else:
            height, gstart = float(growth.start_height[0]), [float(v) for v in growth.start[0]]
            setpoints = np.asarray(growth.setpoints[0], dtype=float).tolist()
        if not (math.isfinite(height) and np.all(np.isfinite(gstart))
                and (setpoints is None or np.all(np.isfinite(setpoints)))):
            return np.full(3, np.nan), np.full(3, np.nan), True  # NaN into ODE would abort the process
        w = self._build(m, height, gstart)
        try:
            return self._steps(w, m, targets_at, gstart, setpoints, on_control, on_physics, setup, before_physics)
        finally:
            w.destroy()

    def _steps(self, w: _World, m: _Model, targets_at, gstart, setpoints, on_control, on_physics, setup,
               before_physics):
        lib, c, ep = self._lib, self.config, self.episode
        if setup is not None:
            setup(w, m)
        start = self._front(w, m)
        if on_control is not None:
            on_control(w, m)
        dt = float(ep.physics_dt)
        gain = c.servo_p / dt
        nc = len(m.control)
        # The servos in one list: (joint id, its position getter, its param setter, cap).
        hinge_get, hinge_set = lib.dJointGetHingeAngle, lib.dJointSetHingeParam
        slider_get, slider_set = lib.dJointGetSliderPosition, lib.dJointSetSliderParam
        servos = []
        for k in m.control + m.growth:
            joint = m.joints[k][2]
            rev = joint.kind == "revolute"
            servos.append((w.joints[k], hinge_get if rev else slider_get, hinge_set if rev else slider_set,
                           float(joint.max_velocity)))
        target = [0.0] * nc + [float(v) for v in gstart]
        VEL = B.dParamVel
        # Contacts: each link's box against the plane writes its points straight into its
        # own slots of the model's dContact array (surfaces already filled in).
        size = ctypes.sizeof(B.dContact)
        offset = B.dContact.geom.offset
        base = ctypes.addressof(m.contacts)
        nmax = c.max_contacts
        # A box whose centre is higher than its half diagonal cannot touch the floor (z = 0):
        # reading the centre's z (ODE's pointer into the body, read in place) is cheaper than
        # a dCollide call that would find nothing, and most links are up in the air.
        pairs = []
        for i, (g, b) in enumerate(zip(w.geoms, w.bodies)):
            slot = base + i * nmax * size
            reach = 0.5 * math.sqrt(sum(v * v for v in m.links[i][2]))
            pairs.append((lib.dBodyGetPosition(b), reach, g, b, slot + offset, [slot + k * size for k in range(nmax)]))
        collide, create, attach, empty = lib.dCollide, lib.dJointCreateContact, lib.dJointAttach, lib.dJointGroupEmpty
        world, group, plane = w.world, w.group, w.plane
        step = lib.dWorldQuickStep if c.solver == "quickstep" else lib.dWorldStep
        # The root's velocities, checked after every physics step: a state left to blow up
        # to NaN makes ODE abort the process (its quaternion normalisation asserts), so the
        # episode ends while the numbers are merely large. ODE returns pointers into the
        # body, valid while it lives: read them in place.
        lvel, avel = lib.dBodyGetLinearVel(w.bodies[0]), lib.dBodyGetAngularVel(w.bodies[0])
        v2, a2 = c.max_speed ** 2, MAX_ANGULAR_SPEED ** 2
        lo, hi = m.lo, m.hi
        # The preroll (k = -1): its physics steps at the start targets (controlled joints 0, the
        # growth joints at their start); then each control step's substeps.
        segments = [(-1, ep.preroll_steps)] if ep.preroll_steps else []
        segments += [(k, ep.substeps) for k in range(ep.control_steps)]
        for k, steps in segments:
            if k >= 0:
                obs = np.array([servos[i][1](servos[i][0]) for i in range(nc)])
                t = np.asarray(targets_at(k, obs), dtype=float)
                if t.shape != (nc,) or not np.all(np.isfinite(t)):
                    return start, np.full(3, np.nan), True
                for i in range(nc):
                    v = float(t[i])
                    target[i] = lo[i] if v < lo[i] else hi[i] if v > hi[i] else v
                if setpoints is not None:
                    target[nc:] = setpoints[k]
            for _ in range(steps):
                for i, (j, get, put, vmax) in enumerate(servos):
                    v = gain * (target[i] - get(j))
                    if v > vmax:
                        v = vmax
                    elif v < -vmax:
                        v = -vmax
                    put(j, VEL, v)
                for at, reach, g, b, geom_at, slots in pairs:
                    if at[2] > reach:
                        continue
                    n = collide(g, plane, nmax, geom_at, size)
                    for s in range(n):
                        attach(create(world, group, slots[s]), b, None)
                if before_physics is not None:
                    before_physics(w, m)
                step(world, dt)
                empty(group)
                if not (lvel[0] * lvel[0] + lvel[1] * lvel[1] + lvel[2] * lvel[2] < v2
                        and avel[0] * avel[0] + avel[1] * avel[1] + avel[2] * avel[2] < a2):
                    return start, np.full(3, np.nan), True
                if on_physics is not None:
                    on_physics(w, m)
            if self._blown_up(w):
                return start, np.full(3, np.nan), True
            if on_control is not None and k >= 0:
                on_control(w, m)
        return start, self._front(w, m), False

    def _check_growth(self, body: Body, growth: GrowthPlan, episodes: int) -> GrowthPlan:
        shape = (episodes, self.episode.control_steps, len(body.growth_joints))
        if growth.size != episodes or np.shape(growth.setpoints) != shape:
            raise ValueError(f"growth setpoints must be {list(shape)}; got {list(np.shape(growth.setpoints))}")
        return growth

    # -- the Simulator interface ----------------------------------------------------------------
    def simulate_batch(self, body: Body, targets: np.ndarray, threads: int = 1,
                       growth: GrowthPlan | None = None) -> BatchResult:
        """One episode per row of ``targets`` [P, K, A] in this process (``threads`` unused:
        the servo loop is Python); ``growth``: each episode's own growth over its lifetime."""
        targets = np.asarray(targets, dtype=float)
        p = targets.shape[0]
        if growth is not None:
            self._check_growth(body, growth, p)
        start, end, unstable = np.zeros((p, 3)), np.zeros((p, 3)), np.zeros(p, dtype=bool)
        K = self.episode.control_steps
        roots = np.empty((p, K + 1, 7)) if wants_root_path(self.episode) else None
        for i in range(p):
            one = None if growth is None else growth.part(i, i + 1)
            rows = targets[i]
            poses = None if roots is None else []
            record = None if poses is None else (lambda w, m, poses=poses: poses.append(self._root_frame(w, m)))
            start[i], end[i], unstable[i] = self._episode(body, lambda k, obs, rows=rows: rows[k], one,
                                                          on_control=record)
            if roots is not None:
                roots[i] = padded_path(poses, K)
        return BatchResult(front_start=start, front_end=end, unstable=unstable, root_path=roots)

    def simulate_policy(self, body: Body, policy: Policy, growth: GrowthPlan | None = None) -> BatchResult:
        """One closed-loop episode; the observation is the controlled joints' positions
        (``growth``: the episode's own growth plan)."""
        if growth is not None:
            self._check_growth(body, growth, 1)
        poses = [] if wants_root_path(self.episode) else None
        record = None if poses is None else (lambda w, m: poses.append(self._root_frame(w, m)))
        s, e, u = self._episode(body, lambda k, obs: policy(k, obs), growth, on_control=record)
        roots = None if poses is None else padded_path(poses, self.episode.control_steps)[None]
        return BatchResult(front_start=s[None], front_end=e[None], unstable=np.array([u]), root_path=roots)

    def _link_poses(self, w: _World) -> tuple[list, list]:
        lib = self._lib
        pos, quat = [], []
        for b in w.bodies:
            pos.append(lib.dBodyGetPosition(b)[:3])
            quat.append(lib.dBodyGetQuaternion(b)[:4])
        return pos, quat

    def trajectory(self, body: Body, targets: np.ndarray, growth: GrowthPlan | None = None) -> Trajectory:
        """Every link's box-centre world pose (w, x, y, z) at the start and after each control
        step (``growth``: the episode's own growth plan); NaN after a blow-up."""
        targets = np.asarray(targets, dtype=float)
        if growth is not None:
            self._check_growth(body, growth, 1)
        positions, quaternions, front = [], [], []

        def record(w, m) -> None:
            p, q = self._link_poses(w)
            positions.append(p)
            quaternions.append(q)
            front.append(self._front(w, m))

        self._episode(body, lambda k, obs: targets[k], growth, on_control=record)
        n = len(body.links)
        while len(positions) < self.episode.control_steps + 1:  # blown up: NaN from there on
            positions.append(np.full((n, 3), np.nan))
            quaternions.append(np.full((n, 4), np.nan))
            front.append(np.full(3, np.nan))
        t = len(positions)
        return Trajectory(
            link_names=[link.name for link in body.links],
            times=np.arange(t) * self.episode.control_dt,
            positions=np.asarray(positions, dtype=float).reshape(t, n, 3),
            quaternions=np.asarray(quaternions, dtype=float).reshape(t, n, 4),
            front=np.asarray(front, dtype=float).reshape(t, 3),
        )

    def probe_joint(self, body: Body, joint_name: str, targets: np.ndarray) -> JointProbe:
        """One episode recording ``joint_name``'s position and motor effort after each physics step.

        The effort is read from ODE's joint feedback (``dJointSetFeedback``): the joint's
        constraint force and torque on the child (body 2), with the axis and lever arm as the
        step starts (the rows' Jacobian). A slider's effort is that force along the axis; a
        hinge's is that torque taken about the anchor (the torque ODE reports is about the
        child's centre of mass, which adds the lever arm of the joint's point force) along the
        axis. Without stops (``joint_limits`` false) the only row
        along the axis is the motor's, so this is exactly the force the motor applied, which
        ODE keeps within ``dParamFMax``.
        """
        targets = np.asarray(targets, dtype=float)
        m = self._model(body)
        if joint_name not in m.joint_index:
            raise KeyError(f"{joint_name!r} is not a joint of {body.name}")
        k = m.joint_index[joint_name]
        child, _, joint = m.joints[k]
        lib, dt = self._lib, self.episode.physics_dt
        feedback = B.dJointFeedback()
        vec = B.dVector3()
        positions, efforts = [], []
        revolute = joint.kind == "revolute"

        def setup(w, m) -> None:
            lib.dJointSetFeedback(w.joints[k], ctypes.byref(feedback))

        frame = []  # the joint's axis and lever arm as the step starts (the rows' Jacobian)

        def before(w, m) -> None:
            j = w.joints[k]
            if revolute:
                lib.dJointGetHingeAxis(j, vec)
                axis = -np.array(vec[:3])  # ODE's axis is the joint's reversed (see _build)
                lib.dJointGetHingeAnchor2(j, vec)
                lever = np.array(vec[:3]) - np.array(lib.dBodyGetPosition(w.bodies[child])[:3])
                frame[:] = [axis, lever]
            else:
                lib.dJointGetSliderAxis(j, vec)
                frame[:] = [-np.array(vec[:3])]

        def record(w, m) -> None:
            j = w.joints[k]
            f2 = np.array(feedback.f2[:3])  # on the child, body 2
            if revolute:
                positions.append(lib.dJointGetHingeAngle(j))
                axis, lever = frame
                efforts.append(float(np.dot(np.array(feedback.t2[:3]) - np.cross(lever, f2), axis)))
            else:
                positions.append(lib.dJointGetSliderPosition(j))
                efforts.append(float(np.dot(f2, frame[0])))

        self._episode(body, lambda k_, obs: targets[k_], setup=setup, before_physics=before, on_physics=record)
        n = len(positions)
        return JointProbe(np.arange(1, n + 1) * dt, np.asarray(positions, dtype=float),
                          np.asarray(efforts, dtype=float))

    def _read_masses(self, body: Body) -> list:
        m = self._model(body)
        w = self._build(m, body.start_height, body.growth_setpoints)
        try:
            out = []
            mass = B.dMass()
            for b in w.bodies:
                self._lib.dBodyGetMass(b, ctypes.byref(mass))
                out.append((mass.mass, (mass.I[0], mass.I[5], mass.I[10])))
            return out
        finally:
            w.destroy()

    def model_mass(self, body: Body) -> float:
        """The sum of the ODE bodies' masses (kg), read back from a world built for ``body``."""
        return float(sum(kg for kg, _ in self._read_masses(body)))

    def model_inertia(self, body: Body) -> np.ndarray:
        """Principal moments [L, 3] (kg m^2) of every link about its centre, in body order,
        read back from ODE (the bodies start unrotated, so the world axes are the link's)."""
        return np.array([moments for _, moments in self._read_masses(body)], dtype=float)

    def close(self) -> None:
        self._models.clear()
        self._last = (None, None)

    @staticmethod
    def engine_version() -> str:
        B.load()
        return f"ode {B.version()}"
