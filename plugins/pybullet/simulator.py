"""The pybullet backend: one DIRECT-mode client per simulator, bodies loaded from URDF.

Why a generated URDF rather than ``createMultiBody``: the URDF is one readable artefact
(``body_to_urdf(body)`` can be opened in any viewer or diffed against the DART backend's),
it carries limits, efforts and every link's inertia (loaded with
``URDF_USE_INERTIA_FROM_FILE``, so pybullet does not recompute them; moments its importer
would refuse are set with ``changeDynamics`` after loading), and loading it is a
one-off cost per body structure: the loaded model is kept while bodies share its
structure (growth changes only start states, limits and caps, given to it by
:func:`~.model.pose`) and every episode starts from ``restoreState``, far cheaper than a
reload.

pybullet is imported inside the class, so importing this module stays cheap, and without
the build banner its C module prints (:mod:`.quiet`).
"""
from __future__ import annotations

import math

import numpy as np

from morphdev.body import Body
from morphdev.episode import EpisodeConfig
from morphdev.simulator import (BatchResult, GrowthPlan, JointProbe, Policy, Simulator, Trajectory, padded_path,
                                wants_root_path)

from .config import PybulletConfig
from .model import SETTABLE, Model, load, pose
from .quiet import pybullet_module
from .urdf import body_to_urdf

def _rotate(q: tuple, v: np.ndarray) -> np.ndarray:
    """Rotate ``v`` by the pybullet quaternion ``q`` = (x, y, z, w)."""
    x, y, z, w = q
    u = np.array([x, y, z])
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


class PybulletSimulator(Simulator):
    """pybullet 3.2.7 in DIRECT mode (no GUI); several instances may live in one process.

    Contacts: only robot-vs-ground (a plane; the URDF is loaded without self-collision);
    ground friction ``config.ground_friction``, each robot link ``body.friction`` (pybullet
    multiplies the two). Links get no damping (pybullet's default 0.04 is set to 0).
    Servos: ``POSITION_CONTROL`` capped at each joint's ``max_effort``, targets held for a
    whole control step (``episode.substeps`` physics steps). With ``config.servo == "vrep"``
    it is the authors' V-REP servo: every physics step the motor constraint asks for the
    velocity ``clip(servo_p * (target - q) / dt, +-Joint.max_velocity)`` (positionGain
    ``servo_p``, velocityGain 1, maxVelocity the joint's cap) and the solver reaches it with
    at most ``max_effort``; ``"pd"`` is the earlier time-constant servo without a velocity cap.
    """

    deterministic = "bitwise"  # same controls, same bits (restoreState restores everything)
    #: Contacts from ``getContactPoints`` with the ground after every physics step (read only).
    reports_contacts = True
    #: The root link's frame after every control step (from the base's pose): episode.fall.
    reports_root_path = True
    #: Growth joints follow a plan within the episode: their motors' targets every control step.
    lifetime_growth = True
    #: What :meth:`export` writes (format -> file suffix): ``python -m morphdev.export``.
    export_formats = {"urdf": ".urdf"}

    def __init__(self, config: PybulletConfig | None = None, episode: EpisodeConfig | None = None):
        super().__init__(config or PybulletConfig(), episode or EpisodeConfig())
        pybullet = pybullet_module()  # without its build banner (.quiet)

        self._p = pybullet
        self._cid = pybullet.connect(pybullet.DIRECT)
        if self._cid < 0:
            raise RuntimeError("pybullet: could not open a DIRECT client")
        c, ep = self.config, self.episode
        pybullet.setTimeStep(ep.physics_dt, physicsClientId=self._cid)
        pybullet.setGravity(0.0, 0.0, -c.gravity, physicsClientId=self._cid)
        pybullet.setPhysicsEngineParameter(
            numSolverIterations=c.solver_iterations, solverResidualThreshold=c.solver_residual_threshold,
            deterministicOverlappingPairs=1, physicsClientId=self._cid
        )
        plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=self._cid)
        self._ground = pybullet.createMultiBody(0, plane, physicsClientId=self._cid)
        pybullet.changeDynamics(
            self._ground, -1, lateralFriction=c.ground_friction, restitution=0.0, physicsClientId=self._cid
        )
        # servo=pd: positionGain from a time constant, so its response does not depend on dt.
        self._kp_rev = min(1.0, ep.physics_dt / c.revolute_time_constant)
        self._kp_pri = min(1.0, ep.physics_dt / c.prismatic_time_constant)
        self._vrep = c.servo == "vrep"
        self._balanced = c.inertia == "balanced"
        self._model: Model | None = None  # one body at a time: others would collide with it
        self.compiles = 0  # URDF loads by this simulator (growth reuses the loaded model)
        self._model_body: Body | None = None  # the body the model was last given

    # -- model cache -------------------------------------------------------------------
    def _load(self, body: Body) -> Model:
        """The loaded model of ``body``: the one loaded if it has ``body``'s structure (given
        ``body``'s start state, limits and caps), else a new load."""
        m = self._model
        if m is not None and body is self._model_body:  # an episode after the last: no key to hash
            return m
        self._model_body = body
        if m is not None and m.structure == body.structure_key(*SETTABLE):
            if m.posed != body.key():
                pose(self._p, self._cid, m, body)
            return m
        self._drop()
        self.compiles += 1
        self._model = load(self._p, self._cid, body, balanced=self._balanced)
        return self._model

    def _drop(self) -> None:
        if self._model is not None:
            self._p.removeState(self._model.state, physicsClientId=self._cid)
            self._p.removeBody(self._model.uid, physicsClientId=self._cid)
            self._model = None

    # -- one episode -------------------------------------------------------------------
    def _vrep_servos(self, m: Model, joints: list[int], targets, efforts: list[float], velocities: list[float]) -> None:
        """The V-REP law on ``joints``: commanded velocity clip(P e / dt, +-v_max), effort capped.

        pybullet's motor row asks for ``positionGain * e / dt + velocityGain * (0 - v) + v``,
        clamped to ``maxVelocity``; with velocityGain 1 the velocity terms cancel and what
        remains is V-REP's law. ``setJointMotorControlArray`` has no ``maxVelocity`` (and the
        URDF's velocity limit does not reach the motor), hence one call per joint.
        """
        p, cid, gain = self._p, self._cid, self.config.servo_p
        for i, t, f, v in zip(joints, targets, efforts, velocities):
            # maxVelocity <= 0 or absent means no clamp in pybullet; omit it for an uncapped joint.
            cap = {"maxVelocity": float(v)} if math.isfinite(v) else {}
            p.setJointMotorControl2(
                m.uid, i, p.POSITION_CONTROL, targetPosition=float(t), targetVelocity=0.0, force=f,
                positionGain=gain, velocityGain=1.0, physicsClientId=cid, **cap,
            )

    def _start(self, body: Body, growth: GrowthPlan | None = None) -> Model:
        """Restore the body's start state and set the growth servos' targets; with a
        one-episode plan, the root and the growth joints start where it says instead (the
        growth servos then get their targets every control step)."""
        m = self._load(body)
        p, cid = self._p, self._cid
        p.restoreState(m.state, physicsClientId=cid)
        if growth is not None:
            self._pose_start(m, body, growth)
        elif m.growth:
            self._growth_targets(m, body.growth_setpoints)
        return m

    def _growth_targets(self, m: Model, setpoints) -> None:
        """The growth joints' motors aimed at ``setpoints``, through the configured servo law."""
        if not m.growth:
            return
        if self._vrep:
            self._vrep_servos(m, m.growth, setpoints, m.growth_effort, m.growth_velocity)
            return
        p = self._p
        p.setJointMotorControlArray(
            m.uid, m.growth, p.POSITION_CONTROL,
            targetPositions=setpoints, targetVelocities=[0.0] * len(m.growth),
            forces=m.growth_effort, positionGains=[self._kp_pri] * len(m.growth),
            velocityGains=[self.config.velocity_gain] * len(m.growth), physicsClientId=self._cid,
        )

    def _pose_start(self, m: Model, body: Body, growth: GrowthPlan) -> None:
        """Put the restored start state at the plan's root height and growth joints' start.

        The saved state stays the body's own (one per loaded model): the base and the growth
        joints are moved as :func:`~.model.pose` moves them, and the contacts are detected at
        that pose, so that the first step warm-starts from this start's contacts (the same
        for every episode with this start) rather than from those saved for the body's. A
        plan starting at the body's own start gives the episode of no plan bit for bit.
        """
        height = float(growth.start_height[0])
        p, cid = self._p, self._cid
        ox, oy, _ = body.root.origin
        cx, cy, cz = body.root.center
        # The base pose pybullet sets is the root's inertial frame, at the box centre (pose()).
        p.resetBasePositionAndOrientation(m.uid, (ox + cx, oy + cy, height + cz), (0.0, 0.0, 0.0, 1.0),
                                          physicsClientId=cid)
        for i, q in zip(m.growth, growth.start[0]):
            p.resetJointState(m.uid, i, float(q), 0.0, physicsClientId=cid)
        p.performCollisionDetection(physicsClientId=cid)

    def _check_growth(self, body: Body, growth: GrowthPlan, episodes: int) -> GrowthPlan:
        shape = (episodes, self.episode.control_steps, len(body.growth_joints))
        if growth.size != episodes or np.shape(growth.setpoints) != shape:
            raise ValueError(f"growth setpoints must be {list(shape)}; got {list(np.shape(growth.setpoints))}")
        return growth

    def _control_step(self, m: Model, targets: np.ndarray) -> None:
        if self._vrep:
            self._vrep_servos(m, m.control, targets, m.control_effort, m.control_velocity)
            return
        p, cid = self._p, self._cid
        n = len(m.control)
        p.setJointMotorControlArray(
            m.uid, m.control, p.POSITION_CONTROL,
            targetPositions=[float(t) for t in targets], targetVelocities=[0.0] * n,
            forces=m.control_effort, positionGains=[self._kp_rev] * n,
            velocityGains=[self.config.velocity_gain] * n, physicsClientId=cid,
        )

    def _root_pose(self, m: Model, body: Body) -> tuple[np.ndarray, tuple]:
        """World position of the root's box centre and its orientation (x, y, z, w)."""
        pos, quat = self._p.getBasePositionAndOrientation(m.uid, physicsClientId=self._cid)
        return np.asarray(pos, dtype=float), quat

    def _front(self, m: Model, body: Body) -> np.ndarray:
        pos, quat = self._root_pose(m, body)
        # The base pose pybullet reports is its inertial frame, at the root box centre.
        offset = np.asarray(body.front, dtype=float) - np.asarray(body.root.center, dtype=float)
        return pos + _rotate(quat, offset)

    def _root_frame(self, m: Model, body: Body) -> list[float]:
        """The root link's frame: position and (w, x, y, z) orientation (the base pose pybullet
        reports is at the root box's centre)."""
        pos, quat = self._root_pose(m, body)
        origin = pos + _rotate(quat, -np.asarray(body.root.center, dtype=float))
        return [*origin.tolist(), quat[3], quat[0], quat[1], quat[2]]

    def _blown_up(self, m: Model, body: Body) -> bool:
        pos, _ = self._root_pose(m, body)
        vel, _ = self._p.getBaseVelocity(m.uid, physicsClientId=self._cid)
        if not (np.all(np.isfinite(pos)) and all(math.isfinite(v) for v in vel)):
            return True
        return math.sqrt(sum(v * v for v in vel)) > self.config.max_speed

    def _contacts_recorder(self, m: Model, contacts: np.ndarray):
        """``on_step`` filling ``contacts`` [physics_steps, links] (body.links order) after each
        of the control steps' physics steps from the contact points with the ground, which
        the step computed (the preroll's steps are not recorded)."""
        row = {-1: 0, **{index: l + 1 for l, index in enumerate(m.link_index)}}
        p, cid, ground = self._p, self._cid, self._ground
        step = [-self.episode.preroll_steps]

        def record(model: Model) -> None:
            s = step[0]
            step[0] += 1
            if s < 0:
                return
            for point in p.getContactPoints(bodyA=model.uid, bodyB=ground, physicsClientId=cid):
                contacts[s, row[point[3]]] = True  # point[3]: linkIndexA

        return record

    def _episode(self, body: Body, targets: np.ndarray, on_step=None, on_control=None,
                 growth: GrowthPlan | None = None, contacts: np.ndarray | None = None,
                 roots: list | None = None) -> tuple:
        """Run one episode (``growth``: a one-episode plan); returns (front_start, front_end, unstable).
        ``contacts`` [physics_steps, links], if given, gets each link's ground contact after
        every physics step (all false if the episode blows up); ``roots`` (a list) gets the
        root's frame at the start and after each control step."""
        m = self._start(body, growth)
        if contacts is not None:
            on_step = self._contacts_recorder(m, contacts)
        step = self._p.stepSimulation
        cid = self._cid
        start = self._front(m, body)
        if roots is not None:
            roots.append(self._root_frame(m, body))
        unstable = False
        setpoints = None if growth is None else np.asarray(growth.setpoints[0], dtype=float).tolist()
        if self.episode.preroll_steps:  # zero targets, the growth joints held at their start
            self._control_step(m, np.zeros(len(m.control)))
            if growth is not None:
                self._growth_targets(m, np.asarray(growth.start[0], dtype=float).tolist())
            for _ in range(self.episode.preroll_steps):
                step(physicsClientId=cid)
                if on_step is not None:
                    on_step(m)
        for k in range(self.episode.control_steps):
            tk = targets(k) if callable(targets) else targets[k]
            if not np.all(np.isfinite(tk)):
                unstable = True
                break
            self._control_step(m, tk)
            if setpoints is not None:
                self._growth_targets(m, setpoints[k])
            for _ in range(self.episode.substeps):
                step(physicsClientId=cid)
                if on_step is not None:
                    on_step(m)
            if self._blown_up(m, body):
                unstable = True
                break
            if roots is not None:
                roots.append(self._root_frame(m, body))
            if on_control is not None:
                on_control(m)
        end = self._front(m, body)
        if unstable:
            # Whatever the solver left behind must not leak into the next episode.
            self._drop()
            end = np.full(3, np.nan)
            if contacts is not None:
                contacts[:] = False
        return start, end, unstable

    # -- the Simulator interface ---------------------------------------------------------
    def simulate_batch(self, body: Body, targets: np.ndarray, threads: int = 1,
                       growth: GrowthPlan | None = None) -> BatchResult:
        """One episode per row of ``targets`` [P, K, A] in this process (``threads`` unused);
        ``growth``: each episode's own growth over its lifetime."""
        targets = np.asarray(targets, dtype=float)
        P = targets.shape[0]
        if growth is not None:
            self._check_growth(body, growth, P)
        start, end = np.zeros((P, 3)), np.zeros((P, 3))
        unstable = np.zeros(P, dtype=bool)
        contacts = self.no_contacts(P, len(body.links)) if self.contacts else None
        K = self.episode.control_steps
        roots = np.empty((P, K + 1, 7)) if wants_root_path(self.episode) else None
        for i in range(P):
            one = None if growth is None else growth.part(i, i + 1)
            poses = None if roots is None else []
            start[i], end[i], unstable[i] = self._episode(body, targets[i], growth=one, roots=poses,
                                                          contacts=None if contacts is None else contacts[i])
            if roots is not None:
                roots[i] = padded_path(poses, K)
        return BatchResult(front_start=start, front_end=end, unstable=unstable, contacts=contacts, root_path=roots)

    def simulate_policy(self, body: Body, policy: Policy, growth: GrowthPlan | None = None) -> BatchResult:
        """One closed-loop episode; the observation is the controlled joints' positions
        (``growth``: the episode's own growth plan)."""
        p, cid = self._p, self._cid
        if growth is not None:
            self._check_growth(body, growth, 1)

        def targets(k: int) -> np.ndarray:
            m = self._model
            obs = np.array([s[0] for s in p.getJointStates(m.uid, m.control, physicsClientId=cid)])
            return np.asarray(policy(k, obs), dtype=float)

        contacts = self.no_contacts(1, len(body.links)) if self.contacts else None
        poses = [] if wants_root_path(self.episode) else None
        s, e, u = self._episode(body, targets, growth=growth, roots=poses,
                                contacts=None if contacts is None else contacts[0])
        roots = None if poses is None else padded_path(poses, self.episode.control_steps)[None]
        return BatchResult(front_start=s[None], front_end=e[None], unstable=np.array([u]), contacts=contacts,
                           root_path=roots)

    def _link_poses(self, m: Model) -> tuple[np.ndarray, np.ndarray]:
        """Box-centre positions [L, 3] and quaternions (w, x, y, z) [L, 4] of every link."""
        p, cid = self._p, self._cid
        pos, quat = p.getBasePositionAndOrientation(m.uid, physicsClientId=cid)
        poses = [(pos, quat)]
        # Without computeForwardKinematics pybullet returns link poses cached before the last
        # step's integration: one step behind the base and the joint positions.
        poses += [(st[0], st[1]) for st in p.getLinkStates(m.uid, m.link_index, computeForwardKinematics=1, physicsClientId=cid)]
        P = np.array([q[0] for q in poses], dtype=float)
        Q = np.array([(q[1][3], q[1][0], q[1][1], q[1][2]) for q in poses], dtype=float)
        return P, Q

    def trajectory(self, body: Body, targets: np.ndarray, growth: GrowthPlan | None = None) -> Trajectory:
        """Every link's box-centre world pose at the start and after each control step
        (``growth``: the episode's own growth plan)."""
        targets = np.asarray(targets, dtype=float)
        if growth is not None:
            self._check_growth(body, growth, 1)
        m = self._start(body, growth)
        frames = [self._link_poses(m)]
        fronts = [self._front(m, body)]

        def record(model: Model) -> None:
            frames.append(self._link_poses(model))
            fronts.append(self._front(model, body))

        # _episode restores the same start state again: cheap, and it keeps one code path.
        self._episode(body, targets, on_control=record, growth=growth)
        T = len(frames)
        return Trajectory(
            link_names=[l.name for l in body.links],
            times=np.arange(T) * self.episode.control_dt,
            positions=np.stack([f[0] for f in frames]),
            quaternions=np.stack([f[1] for f in frames]),
            front=np.stack(fronts),
        )

    def probe_joint(self, body: Body, joint_name: str, targets: np.ndarray) -> JointProbe:
        """Position and applied motor effort of ``joint_name`` after every physics step."""
        targets = np.asarray(targets, dtype=float)
        m = self._load(body)
        j = m.joint_index[joint_name]
        pos: list[float] = []
        eff: list[float] = []

        def record(model: Model) -> None:
            s = self._p.getJointState(model.uid, j, physicsClientId=self._cid)
            pos.append(s[0])
            eff.append(s[3])  # appliedJointMotorTorque: the servo's capped effort this step

        self._episode(body, targets, on_step=record)
        n = len(pos)
        return JointProbe(
            times=np.arange(1, n + 1) * self.episode.physics_dt, positions=np.array(pos), efforts=np.array(eff)
        )

    def model_inertia(self, body: Body) -> np.ndarray:
        """Principal moments [L, 3] (kg m^2) of every link, in body order, read back from pybullet."""
        m = self._load(body)
        p, cid = self._p, self._cid
        index = [-1] + m.link_index
        return np.array([p.getDynamicsInfo(m.uid, i, physicsClientId=cid)[2] for i in index], dtype=float)

    def model_mass(self, body: Body) -> float:
        """Sum of the loaded links' masses, read back from pybullet."""
        m = self._load(body)
        p, cid = self._p, self._cid
        n = p.getNumJoints(m.uid, physicsClientId=cid)
        return float(sum(p.getDynamicsInfo(m.uid, i, physicsClientId=cid)[0] for i in range(-1, n)))

    def urdf(self, body: Body) -> str:
        """The URDF of ``body`` with every link's own inertia (for inspection and other tools).

        The file loaded differs only where pybullet's importer would zero a link's moments
        (see :func:`~morphdev_plugins.pybullet.urdf.body_to_urdf`); those are set after loading.
        """
        return body_to_urdf(body.balanced() if self._balanced else body)

    def export(self, body: Body, fmt: str = "urdf", source: str | None = None) -> str:
        """The URDF this simulator loads for ``body``, with a comment giving every setting it
        makes after loading (:mod:`~.export`); ``source`` is named in the comment."""
        if fmt not in self.export_formats:
            raise ValueError(f"{fmt}: pybullet exports {', '.join(self.export_formats)}")
        from .export import to_urdf

        own = body.balanced() if self._balanced else body
        return to_urdf(own, self.config, self.episode, (self._kp_rev, self._kp_pri), source)

    def close(self) -> None:
        if getattr(self, "_cid", -1) >= 0:
            try:
                self._p.disconnect(physicsClientId=self._cid)
            except self._p.error:
                pass
            self._cid = -1
            self._model = None

    def __del__(self) -> None:
        self.close()

    @staticmethod
    def engine_version() -> str:
        from importlib.metadata import version

        return f"pybullet {version('pybullet')}"
