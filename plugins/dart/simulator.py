"""The DART backend: dartpy 6.20, one world per body (cached) and per thread.

Servo law (every 5 ms physics step): each joint is a DART SERVO actuator, i.e. a velocity
constraint the contact solver meets with an effort inside the joint's cap
(``Joint.max_effort``: 2.5 N m, 50 N). The position loop runs here in Python. With
``servo="vrep"`` (the authors' V-REP servo) the commanded velocity is
``clip(servo_p * (target - q) / dt, +-Joint.max_velocity)``: the joint slews at the velocity
cap while the error is large, then approaches its target geometrically (the error shrinks
by ``1 - servo_p`` a step) whenever the effort cap allows. ``servo="pd"`` commands
``gain * (target - q)`` uncapped. The effort cap is enforced by the solver itself. Targets
are held for a whole control step (``episode.substeps`` physics steps).

Repeatability: with the ODE detector the same controls repeated bitwise in every test here,
but DART does not promise it (FCL differed by ~6e-11 after other episodes), so the backend
declares ``deterministic = 1e-9``.
"""
from __future__ import annotations

import numpy as np

from morphdev.body import Body
from morphdev.episode import EpisodeConfig
from morphdev.simulator import (BatchResult, GrowthPlan, JointProbe, Policy, Simulator, Trajectory, padded_path,
                                wants_root_path)

from .config import DartConfig

# rad/s or m/s: far above any servo's reach (even uncapped, gain 20/s x pi rad ~ 63 rad/s),
# so only a blown-up state exceeds it.
MAX_SPEED = 1.0e3
# m or rad: any generalized coordinate beyond this means the state has blown up.
MAX_COORDINATE = 1.0e3
# Compiled worlds (one per body structure) kept per simulator, oldest dropped first.
CACHED_BODIES = 8


def quaternion_wxyz(r: np.ndarray) -> np.ndarray:
    """A rotation matrix as a unit quaternion (w, x, y, z), w >= 0 (Shepperd's method)."""
    t = np.trace(r)
    if t > 0.0:
        s = 2.0 * np.sqrt(1.0 + t)
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        q = [0.0, 0.0, 0.0, 0.0]
        q[0] = (r[k, j] - r[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + k] = (r[k, i] + r[i, k]) / s
    q = np.asarray(q)
    return q if q[0] >= 0.0 else -q


class DartSimulator(Simulator):
    """Backend ``sim=dart``: see the module docstring and docs/backends.md."""

    # simulate_batch(threads=N) can step N worlds in N threads, but the Python servo law
    # between steps holds the GIL: 2 threads ran at 0.6-0.7x of one (benchmarks/results.md),
    # so the default evaluator uses worker processes for DART instead.
    native_batch = False
    #: Same controls after a reset give the same fitness within this (not bitwise).
    #: The root node's transform after every control step: episode.fall.
    reports_root_path = True
    deterministic = 1e-9
    #: Contacts from the world's last collision result after every physics step (read only).
    reports_contacts = True
    #: Growth joints follow a plan within the episode: their servo setpoints every control step.
    lifetime_growth = True

    def __init__(self, config: DartConfig | None = None, episode: EpisodeConfig | None = None):
        super().__init__(config or DartConfig(), episode or EpisodeConfig())
        self._cache: dict[tuple, object] = {}
        self.compiles = 0  # worlds built by this simulator (growth reuses them)
        self._last: tuple = (None, None)  # (body, world) of the last lookup
        self._extra: list[DartSimulator] = []  # one more simulator per extra thread
        self._pool = None
        self._pool_size = 0

    # -- model cache and reset ------------------------------------------------------------
    def compiled(self, body: Body):
        """The world built for ``body``'s structure, set to ``body`` (see ``CompiledBody``).

        Bodies differing only in start state, joint limits or caps (every growth of the
        legged family) share one world; :func:`~.builder.pose` sets their differences.
        """
        from .builder import SETTABLE, compile_body, pose

        if body is self._last[0]:  # the body of the last call: its key need not be hashed again
            return self._last[1]
        key = body.structure_key(*SETTABLE)
        cb = self._cache.get(key)
        if cb is None:
            while len(self._cache) >= CACHED_BODIES:
                self._cache.pop(next(iter(self._cache)))
            cb = self._cache[key] = compile_body(body, self.episode.physics_dt, self.config.collision_detector,
                                                 balanced=self.config.inertia == "balanced")
            self.compiles += 1
        elif cb.posed != body.key():
            pose(cb, body)
        self._last = (body, cb)
        return cb

    def _reset(self, cb, q0: np.ndarray | None = None) -> None:
        """Back to the start pose (``q0``, default the body's ``cb.q0``): positions,
        velocities, forces, commands, contacts, time."""
        robot = cb.robot
        n = robot.getNumDofs()
        robot.setPositions(cb.q0 if q0 is None else q0)
        robot.setVelocities(np.zeros(n))
        robot.resetAccelerations()
        robot.resetCommands()
        robot.resetGeneralizedForces()
        robot.clearExternalForces()
        robot.clearConstraintImpulses()
        cb.world.getConstraintSolver().clearLastCollisionResult()
        cb.world.reset()
        robot.computeForwardKinematics(True, True, True)

    # -- the stepping loop ----------------------------------------------------------------
    def _front(self, cb, body: Body) -> np.ndarray:
        return np.asarray(cb.nodes[0].getWorldTransform().multiply(np.asarray(body.front, float)))

    @staticmethod
    def _contacts_recorder(cb, contacts: np.ndarray, preroll: int):
        """``on_physics_step`` filling ``contacts`` [physics_steps, links] (body.links order)
        from the body nodes in the step's collision result (the robot collides with the
        ground only); the preroll's steps are not recorded."""
        row = {node.getName(): l for l, node in enumerate(cb.nodes)}
        result = cb.world.getLastCollisionResult
        step = [-preroll]

        def record(cb) -> None:
            s = step[0]
            step[0] += 1
            if s < 0:
                return
            for node in result().getCollidingBodyNodes():
                l = row.get(node.getName())
                if l is not None and node.getSkeleton().getName() == cb.robot.getName():
                    contacts[s, l] = True

        return record

    @staticmethod
    def _root_frame(cb) -> list[float]:
        """The root link's frame (its node's transform): position and (w, x, y, z) orientation."""
        tf = cb.nodes[0].getWorldTransform()
        return [*np.asarray(tf.translation(), dtype=float).tolist(), *quaternion_wxyz(tf.rotation()).tolist()]

    def _episode(
        self, body: Body, targets_at, on_control_step=None, on_physics_step=None, cb=None,
        growth: GrowthPlan | None = None, contacts: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, bool]:
        """One episode (see :meth:`_run_episode`); ``contacts`` [physics_steps, links], if
        given, gets each link's ground contact after every physics step (all false if the
        episode blows up)."""
        if contacts is None:
            return self._run_episode(body, targets_at, on_control_step, on_physics_step, cb, growth)
        cb = self.compiled(body) if cb is None else cb
        record = self._contacts_recorder(cb, contacts, self.episode.preroll_steps)
        start, end, unstable = self._run_episode(body, targets_at, on_control_step, record, cb, growth)
        if unstable:
            contacts[:] = False
        return start, end, unstable

    def _run_episode(
        self, body: Body, targets_at, on_control_step=None, on_physics_step=None, cb=None,
        growth: GrowthPlan | None = None,
    ) -> tuple[np.ndarray, np.ndarray, bool]:
        """One episode; ``targets_at(k, obs)`` gives control step k's targets.

        ``on_control_step(cb)`` runs at the start pose and after every control step,
        ``on_physics_step(cb)`` after every physics step (recording hooks). Returns (front
        start, front end, unstable). Never raises on a blow-up. ``cb``: ``compiled(body)``,
        when the caller already has it (a batch looks it up once). ``growth``: a one-episode
        plan (its start, and its growth setpoints step by step).
        """
        if cb is None:
            cb = self.compiled(body)
        grow = None
        if growth is None:
            self._reset(cb)
        else:
            self._reset(cb, self._start_positions(cb, growth))
            grow = np.asarray(growth.setpoints[0], dtype=float)
        robot, world = cb.robot, cb.world
        gain, vmax = self._servo_law(cb)
        if vmax is not None:
            vmin = -vmax
        release = self.config.servo == "vrep"
        jd, jlo, jhi = cb.joint_dofs, cb.joint_lower, cb.joint_upper
        if len(jd) and np.array_equal(jd, np.arange(jd[0], jd[0] + len(jd))):
            jd = slice(int(jd[0]), int(jd[0]) + len(jd))  # a view: cheaper than fancy indexing
        setpoint = cb.q0.copy()  # growth dofs stay at the extension; the root is passive
        start = self._front(cb, body)
        if on_control_step is not None:
            on_control_step(cb)
        # The preroll (k = -1): its physics steps at zero targets, the growth joints at their
        # start; then each control step's substeps.
        pre = self.episode.preroll_steps
        segments = [(-1, pre)] if pre else []
        segments += [(k, self.episode.substeps) for k in range(self.episode.control_steps)]
        try:
            for k, steps in segments:
                q = robot.getPositions()
                # Setpoints are clipped to the target range, inside the joint range (as
                # MuJoCo's ctrlrange does): at a position limit DART's joint constraint
                # replaces the servo by the stop, so a servo aimed past the limit would press
                # on it with unbounded force.
                wanted = np.zeros(len(cb.control_dofs)) if k < 0 else targets_at(k, q[cb.control_dofs])
                setpoint[cb.control_dofs] = np.clip(wanted, cb.control_lower, cb.control_upper)
                if grow is not None:
                    setpoint[cb.growth_dofs] = growth.start[0] if k < 0 else grow[k]
                for _ in range(steps):
                    if release:
                        # A joint that came to rest on a position limit ends the step a
                        # rounding error (~1e-12) beyond it; DART then lets its stop replace
                        # the servo for good, so the joint could never be driven off the
                        # limit again. Put such a joint back on the limit.
                        qj = q[jd]
                        if (qj < jlo).any() or (qj > jhi).any():
                            q[jd] = np.clip(qj, jlo, jhi)
                            robot.setPositions(q)
                    # world.step() zeroes commands unless told not to; we rewrite them anyway.
                    command = gain * (setpoint - q)
                    if vmax is not None:
                        # minimum/maximum in place: half the cost of np.clip on these sizes.
                        np.minimum(command, vmax, out=command)
                        np.maximum(command, vmin, out=command)
                    robot.setCommands(command)
                    world.step(False)
                    q = robot.getPositions()
                    # Checked every step, before the next step's collision pass: ODE aborts
                    # the whole process (an assertion, not an exception) on huge AABBs.
                    # ``not <`` is also true for NaN.
                    # The root's translation (free-joint coordinates 3..5) is enough: every
                    # link hangs from it within a leg's length.
                    if not np.abs(q[3:6]).max() < MAX_COORDINATE:
                        return start, np.full(3, np.nan), True
                    if on_physics_step is not None:
                        on_physics_step(cb)
                if self._blown_up(q, robot.getVelocities()):
                    return start, np.full(3, np.nan), True
                if on_control_step is not None and k >= 0:
                    on_control_step(cb)
        except Exception:  # a solver failure counts as a blow-up, never as a crash
            return start, np.full(3, np.nan), True
        return start, self._front(cb, body), False

    @staticmethod
    def _start_positions(cb, growth: GrowthPlan) -> np.ndarray:
        """The start positions [n_dofs] of a one-episode plan: the body's, with the plan's
        root height and growth joints' start."""
        q0 = cb.q0.copy()
        q0[5] = growth.start_height[0]  # free joint: [rotation vector, translation]
        q0[cb.growth_dofs] = growth.start[0]
        return q0

    def _check_growth(self, cb, growth: GrowthPlan, episodes: int) -> GrowthPlan:
        shape = (episodes, self.episode.control_steps, len(cb.growth_dofs))
        if growth.size != episodes or np.shape(growth.setpoints) != shape:
            raise ValueError(f"growth setpoints must be {list(shape)}; got {list(np.shape(growth.setpoints))}")
        return growth

    def _servo_law(self, cb) -> tuple[np.ndarray, np.ndarray | None]:
        """Per-dof gain (1/s) of the velocity command, and its velocity cap (None: no cap).

        ``vrep``: gain ``servo_p / physics_dt`` on every joint, capped at ``max_velocity``
        (the cap is skipped when no joint has one: clipping to infinity changes nothing).
        ``pd``: ``servo_gain`` / ``growth_gain``, uncapped. The root's gain is 0 (passive).
        """
        gain = np.zeros(cb.robot.getNumDofs())
        c = self.config
        if c.servo == "pd":
            gain[cb.control_dofs] = c.servo_gain
            gain[cb.growth_dofs] = c.growth_gain
            return gain, None
        gain[cb.joint_dofs] = c.servo_p / self.episode.physics_dt
        capped = bool(np.isfinite(cb.max_velocity).any())
        return gain, (cb.max_velocity if capped else None)

    @staticmethod
    def _blown_up(q: np.ndarray, v: np.ndarray) -> bool:
        """Non-finite state, or speeds no servo can produce (DART zeroes NaN accelerations
        and carries on, so a blow-up can show as huge but finite numbers)."""
        return not (np.all(np.isfinite(q)) and np.all(np.isfinite(v)) and np.max(np.abs(v)) < MAX_SPEED)

    # -- the Simulator interface ----------------------------------------------------------
    def simulate_batch(self, body: Body, targets: np.ndarray, threads: int = 1,
                       growth: GrowthPlan | None = None) -> BatchResult:
        """One episode per row of ``targets`` [P, control_steps, controls]; ``growth``: each
        episode's own growth over its lifetime.

        ``threads > 1`` splits the rows over that many threads, each stepping its own world
        (dartpy releases the GIL inside ``World.step``); every episode starts from a reset,
        so the result does not depend on ``threads``.
        """
        targets = np.asarray(targets, dtype=float)
        p = targets.shape[0]
        start, end, unstable = np.zeros((p, 3)), np.zeros((p, 3)), np.zeros(p, dtype=bool)
        contacts = self.no_contacts(p, len(body.links)) if self.contacts else None
        if growth is not None:
            self._check_growth(self.compiled(body), growth, p)
        K = self.episode.control_steps
        roots = np.empty((p, K + 1, 7)) if wants_root_path(self.episode) else None

        def run(lane: "DartSimulator", rows: range) -> None:
            cb = lane.compiled(body)  # once per batch: hashing body.key() per episode showed in profiles
            for i in rows:
                one = None if growth is None else growth.part(i, i + 1)
                poses = None if roots is None else []
                record = None if poses is None else (lambda cb, poses=poses: poses.append(lane._root_frame(cb)))
                start[i], end[i], unstable[i] = lane._episode(body, lambda k, obs, i=i: targets[i, k], cb=cb,
                                                              growth=one, on_control_step=record,
                                                              contacts=None if contacts is None else contacts[i])
                if roots is not None:
                    roots[i] = padded_path(poses, K)

        n = max(1, min(int(threads), p))
        if n == 1:
            run(self, range(p))
        else:
            lanes = self._lanes(n)
            chunks = np.array_split(np.arange(p), n)
            futures = [self._pool.submit(run, lane, range(c[0], c[-1] + 1)) for lane, c in zip(lanes, chunks) if len(c)]
            for f in futures:
                f.result()
        return BatchResult(front_start=start, front_end=end, unstable=unstable, contacts=contacts, root_path=roots)

    def _lanes(self, n: int) -> list["DartSimulator"]:
        """``n`` simulators (this one first), each with its own worlds, and a pool of ``n``."""
        from concurrent.futures import ThreadPoolExecutor

        while len(self._extra) < n - 1:
            self._extra.append(DartSimulator(self.config, self.episode))
        if self._pool is None or self._pool_size < n:
            if self._pool is not None:
                self._pool.shutdown()
            self._pool, self._pool_size = ThreadPoolExecutor(n, thread_name_prefix="dart"), n
        return [self] + self._extra[: n - 1]

    def simulate_policy(self, body: Body, policy: Policy, growth: GrowthPlan | None = None) -> BatchResult:
        """One closed-loop episode; the observation is the controlled joints' positions
        (``growth``: the episode's own growth plan)."""
        if growth is not None:
            self._check_growth(self.compiled(body), growth, 1)
        contacts = self.no_contacts(1, len(body.links)) if self.contacts else None
        poses = [] if wants_root_path(self.episode) else None
        record = None if poses is None else (lambda cb: poses.append(self._root_frame(cb)))
        s, e, u = self._episode(body, lambda k, obs: np.asarray(policy(k, obs), dtype=float), growth=growth,
                                on_control_step=record, contacts=None if contacts is None else contacts[0])
        roots = None if poses is None else padded_path(poses, self.episode.control_steps)[None]
        return BatchResult(front_start=s[None], front_end=e[None], unstable=np.array([u]), contacts=contacts,
                           root_path=roots)

    def trajectory(self, body: Body, targets: np.ndarray, growth: GrowthPlan | None = None) -> Trajectory:
        """Every link's box-centre pose at the start and after each control step (``growth``:
        the episode's own growth plan)."""
        targets = np.asarray(targets, dtype=float)
        if growth is not None:
            self._check_growth(self.compiled(body), growth, 1)
        positions, quaternions, front = [], [], []

        def record(cb) -> None:
            pos, quat = [], []
            for node, center in zip(cb.nodes, cb.centers):
                tf = node.getWorldTransform()
                pos.append(tf.multiply(center))
                quat.append(quaternion_wxyz(tf.rotation()))
            positions.append(pos)
            quaternions.append(quat)
            front.append(self._front(cb, body))

        self._episode(body, lambda k, obs: targets[k], on_control_step=record, growth=growth)
        n_links = len(body.links)
        while len(positions) < self.episode.control_steps + 1:  # blown up: NaN from there on
            positions.append(np.full((n_links, 3), np.nan))
            quaternions.append(np.full((n_links, 4), np.nan))
            front.append(np.full(3, np.nan))
        t = len(positions)
        return Trajectory(
            link_names=[link.name for link in body.links],
            times=np.arange(t) * self.episode.control_dt,
            positions=np.asarray(positions, dtype=float).reshape(t, len(body.links), 3),
            quaternions=np.asarray(quaternions, dtype=float).reshape(t, len(body.links), 4),
            front=np.asarray(front, dtype=float).reshape(t, 3),
        )

    def probe_joint(self, body: Body, joint_name: str, targets: np.ndarray) -> JointProbe:
        """One episode recording ``joint_name``'s position and servo effort each physics step.

        The effort is the joint constraint's impulse over the step divided by the step: the
        force the solver applied, which it keeps inside ``[-max_effort, max_effort]``. (Were
        the joint pushed onto a position limit, DART's constraint would report the stop's
        reaction instead; setpoints are clipped to the range so the servo never aims there.)
        """
        targets = np.asarray(targets, dtype=float)
        cb = self.compiled(body)
        joint = cb.robot.getJoint(joint_name)
        if joint is None:
            raise KeyError(f"{joint_name!r} is not a joint of {body.name}")
        dof = joint.getIndexInSkeleton(0)
        dt = self.episode.physics_dt
        times, positions, efforts = [], [], []

        def record(cb) -> None:
            times.append(cb.world.getTime())
            positions.append(cb.robot.getPosition(dof))
            efforts.append(joint.getConstraintImpulse(0) / dt)

        self._episode(body, lambda k, obs: targets[k], on_physics_step=record, cb=cb)
        return JointProbe(np.asarray(times), np.asarray(positions), np.asarray(efforts))

    def model_inertia(self, body: Body) -> np.ndarray:
        """Principal moments [L, 3] (kg m^2) of every link about its centre of mass, in body
        order, as DART holds them (the links' frames are their principal axes)."""
        return np.array([np.diag(node.getInertia().getMoment()) for node in self.compiled(body).nodes], dtype=float)

    def model_mass(self, body: Body) -> float:
        """The robot skeleton's total mass as DART holds it (kg)."""
        return float(self.compiled(body).robot.getMass())

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None
        for lane in self._extra:
            lane.close()
        self._extra.clear()
        self._cache.clear()
        self._last = (None, None)

    @staticmethod
    def engine_version() -> str:
        import dartpy

        return f"dartpy {dartpy.__version__}"
