"""The MuJoCo backend: compiled bodies, batched open-loop episodes, trajectories, policies.

Three paths run a batch of open-loop episodes and give bitwise identical results (tested):
``mujoco.rollout`` (native thread pool over the whole control array; the default, it was
the fastest here), ``mujoco.batch.Batch`` (native threads, stepped once per control step)
and a plain Python ``mj_step`` loop (the reference). Every episode starts from the same
state: ``mj_resetData``, root at ``body.start_height``, each growth joint at its setpoint
(``body.growth_setpoints``).

Instability: MuJoCo does not produce NaN states; on a bad acceleration it warns and resets
the data, and on a bad control it warns and zeroes the controls. Any warning counter that
rises during an episode therefore marks it ``unstable`` (``mujoco.rollout`` stops such an
episode and repeats its last state, which the non-increasing time reveals), as does a
non-finite state or a root higher than ``config.max_height``. An unstable episode's
``front_end`` is NaN in every path.
"""
from __future__ import annotations

from collections import OrderedDict

import mujoco
import mujoco.rollout
import numpy as np

from morphdev.body import Body
from morphdev.config import ConfigError
from morphdev.episode import EpisodeConfig
from morphdev.simulator import (BatchResult, GrowthPlan, JointProbe, Policy, Simulator, Trajectory, padded_path,
                                wants_root_path)

from .compile import SETTABLE, Compiled, compile_body, pose
from .config import EXPORT_FORMATS, MujocoConfig

_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS
_CTRL = mujoco.mjtState.mjSTATE_CTRL


def _no_log_file() -> None:
    """Stop MuJoCo writing MUJOCO_LOG.TXT into the working directory on every warning.

    Warnings still go to the console, and the episode is marked unstable; a run directory
    should not gain a stray log file because one episode of thousands blew up.
    """
    log = mujoco.MjLogConfig.get()
    if log.logto_file:
        log.logto_file = False
        log.set()


class MujocoSimulator(Simulator):
    """MuJoCo backend (``sim=mujoco``).

    Compiled models are cached by the body's structure (``Body.structure_key`` without the
    joints' limits and caps): a body that differs from a cached one only in its start
    height, leg extension, joint ranges or servo caps is written into that model in place
    (:func:`~.model.pose`), with the fields a fresh compile would give. ``compiles``
    counts the models compiled.
    """

    native_batch = True
    #: Contacts from one touch sensor per link (compile.add_touch_sensors), compiled into the
    #: models only while :meth:`report_contacts` is on.
    reports_contacts = True
    #: Growth joints follow a plan within the episode: their actuators' controls per step.
    lifetime_growth = True
    deterministic = "bitwise"  # same controls, same bits (any path, any thread count)
    #: The root's free joint (its frame, qpos x y z qw qx qy qz) after every control step: episode.fall.
    reports_root_path = True
    #: The V-REP servo's motor closes c / (1 + c) of its velocity error per step
    #: (c = vrep_stiffness, 3: 3/4), so the second step after a torque-limited start is
    #: 1/16 = 6.25 % short of the cap (compile.py).
    servo_slew_rtol = 0.07
    #: The growth joints' motor (vrep_growth_stiffness 10) gives way 1.3 mm under the
    #: standing robot's weight; a stiffer one chatters at its 50 N cap while walking.
    servo_sag_prismatic_tol = 0.002
    #: The same motor gives way up to 2.95 mm under the trotting robot at a fixed stage 1,
    #: so a leg ramping from stage 0 to 1 under the trot (the suite's ramp check) falls up to
    #: 3.05 mm behind its setpoint; pybullet's and DART's velocity constraints 1.1 mm.
    growth_ramp_tol = 0.004
    #: Compiled structures kept, least recently used dropped (growth changes no structure).
    cache_size = 8
    #: What :meth:`export` writes (format -> file suffix).
    export_formats = EXPORT_FORMATS

    def __init__(self, config: MujocoConfig | None = None, episode: EpisodeConfig | None = None):
        super().__init__(config or MujocoConfig(), episode or EpisodeConfig())
        _no_log_file()
        self._cache: OrderedDict[tuple, tuple[Compiled, list[mujoco.MjData]]] = OrderedDict()
        self._pools: dict[int, mujoco.rollout.Rollout] = {}
        self.compiles = 0  # models compiled by this simulator (growth reuses them)
        self._last: tuple = (None, None)  # (body, cache entry) of the last lookup

    def report_contacts(self, on: bool = True) -> None:
        """Fill ``BatchResult.contacts`` from the links' touch sensors (models with them are
        compiled and cached apart from those without)."""
        super().report_contacts(on)
        self._last = (None, None)

    # -- models and data ------------------------------------------------------------------

    def compiled(self, body: Body) -> Compiled:
        """The compiled model of ``body``, posed for it (see :class:`~.model.Compiled`)."""
        return self._entry(body)[0]

    def _entry(self, body: Body) -> tuple[Compiled, list[mujoco.MjData]]:
        if body is self._last[0]:  # the body of the last call: its key need not be hashed again
            return self._last[1]
        # Bodies that differ only in start state, joint ranges or caps (every growth the
        # legged family has) share one model; pose() writes their differences into it.
        key = body.structure_key(*SETTABLE)
        if self.contacts:  # the same structure with touch sensors is another model
            key = (key, "touch")
        entry = self._cache.get(key)
        if entry is None:
            entry = (compile_body(body, self.config, self.episode.physics_dt, contacts=self.contacts), [])
            self.compiles += 1
            self._cache[key] = entry
            while len(self._cache) > self.cache_size:
                self._cache.popitem(last=False)
        elif entry[0].posed != body.key():
            pose(entry[0], body, self.config)
        self._cache.move_to_end(key)
        self._last = (body, entry)
        return entry

    def _datas(self, body: Body, n: int) -> tuple[Compiled, list[mujoco.MjData]]:
        """The compiled body and at least ``n`` MjData of it, reused across calls."""
        compiled, datas = self._entry(body)
        while len(datas) < n:
            datas.append(mujoco.MjData(compiled.model))
        return compiled, datas

    def reset_data(self, c: Compiled, d: mujoco.MjData, growth: GrowthPlan | None = None, index: int = 0) -> None:
        """The start state of every episode: root raised, growth joints extended (episode
        ``index`` of ``growth``'s own start, if a plan is given)."""
        mujoco.mj_resetData(c.model, d)
        d.qpos[:] = c.initial_qpos if growth is None else self._start_qpos(c, growth)[index]
        d.ctrl[:] = c.initial_ctrl

    def _start_qpos(self, c: Compiled, growth: GrowthPlan) -> np.ndarray:
        """Each episode's start configuration [P, nq]: the body's, with the plan's root height
        and growth joints' start."""
        qpos = np.tile(c.initial_qpos, (growth.size, 1))
        qpos[:, c.root_qpos + 2] = growth.start_height
        qpos[:, c.growth_qpos] = growth.start
        return qpos

    def _front(self, c: Compiled, d: mujoco.MjData, qpos: np.ndarray) -> np.ndarray:
        """World position of the front site at configuration ``qpos`` (MuJoCo's kinematics)."""
        d.qpos[:] = qpos
        mujoco.mj_kinematics(c.model, d)
        return d.site_xpos[c.front_site].copy()

    def _controls(self, c: Compiled, targets: np.ndarray, growth: GrowthPlan | None = None) -> np.ndarray:
        """Per-physics-step ctrl [P, preroll + K * substeps, nu]: the preroll's steps at zero
        targets (growth joints at their start), then the targets held, growth joints at their
        setpoints (the plan's, step by step, if one is given)."""
        p, k, a = targets.shape
        if a != c.n_controls:
            raise ValueError(f"targets have {a} controls; the body has {c.n_controls}")
        ctrl = np.empty((p, k, c.model.nu))
        ctrl[:, :, :a] = targets
        ctrl[:, :, a:] = c.initial_ctrl[a:]
        if growth is not None:
            ctrl[:, :, a : a + len(c.growth_qpos)] = self._check_growth(c, growth, p).setpoints
        steps = np.repeat(ctrl, self.episode.substeps, axis=1)
        if not self.episode.preroll_steps:
            return steps
        return np.concatenate([np.repeat(self._preroll_ctrl(c, growth, p)[:, None], self.episode.preroll_steps,
                                         axis=1), steps], axis=1)

    def _preroll_ctrl(self, c: Compiled, growth: GrowthPlan | None, episodes: int) -> np.ndarray:
        """The ctrl [P, nu] of the preroll: controlled targets 0, growth joints at their start."""
        ctrl = np.tile(c.initial_ctrl, (episodes, 1))
        if growth is not None:
            a = c.n_controls
            ctrl[:, a : a + len(c.growth_qpos)] = growth.start
        return ctrl

    def _check_growth(self, c: Compiled, growth: GrowthPlan, episodes: int) -> GrowthPlan:
        shape = (episodes, self.episode.control_steps, len(c.growth_qpos))
        if np.shape(growth.setpoints) != shape:
            raise ValueError(f"growth setpoints must be {list(shape)}; got {list(np.shape(growth.setpoints))}")
        return growth

    def _check_targets(self, targets: np.ndarray) -> np.ndarray:
        targets = np.ascontiguousarray(targets, dtype=np.float64)
        if targets.ndim != 3 or targets.shape[1] != self.episode.control_steps:
            raise ValueError(
                f"targets must be [P, {self.episode.control_steps}, controls]; got {targets.shape}"
            )
        return targets

    # -- the batch paths ------------------------------------------------------------------

    def simulate_batch(self, body: Body, targets: np.ndarray, threads: int = 1,
                       growth: GrowthPlan | None = None) -> BatchResult:
        """Episodes for targets [P, control_steps, controls] on ``threads`` native threads;
        ``growth``: each episode's own growth over its lifetime."""
        targets = self._check_targets(targets)
        threads = max(1, int(threads))
        if len(targets) == 0:
            empty = np.empty((0, 3))
            return BatchResult(front_start=empty, front_end=empty.copy(), unstable=np.empty(0, dtype=bool))
        path = self.config.batch_path
        contacts = self.no_contacts(len(targets), len(body.links)) if self.contacts else None
        if path == "rollout":
            qpos_end, ok, roots = self._run_rollout(body, targets, threads, growth, contacts)
        elif path == "batch":
            qpos_end, ok, roots = self._run_batch(body, targets, threads, growth, contacts)
        else:
            qpos_end, ok, roots = self._run_python(body, targets, growth, contacts)
        return self._result(body, qpos_end, ok, growth, roots, contacts)

    def _result(self, body: Body, qpos_end: np.ndarray, ok: np.ndarray, growth: GrowthPlan | None = None,
                roots: np.ndarray | None = None, contacts: np.ndarray | None = None) -> BatchResult:
        c, datas = self._datas(body, 1)
        d = datas[0]
        p = len(qpos_end)
        if growth is None:
            start = np.tile(self._front(c, d, c.initial_qpos), (p, 1))
        else:
            start = np.array([self._front(c, d, q) for q in self._start_qpos(c, growth)])
        ok = ok & np.all(np.isfinite(qpos_end), axis=1)
        end = np.full((p, 3), np.nan)
        for i in np.flatnonzero(ok):
            end[i] = self._front(c, d, qpos_end[i])
        if contacts is not None:
            contacts[~ok] = False  # an episode that blew up reports no contacts
        return BatchResult(front_start=start, front_end=end, unstable=~ok, contacts=contacts, root_path=roots)

    def _start_roots(self, c: Compiled, growth: GrowthPlan | None, episodes: int) -> np.ndarray:
        """Each episode's root pose at the start [P, 7] (the root path's first entry)."""
        r = c.root_qpos
        if growth is None:
            return np.tile(c.initial_qpos[r : r + 7], (episodes, 1))
        return self._start_qpos(c, growth)[:, r : r + 7]

    def _run_rollout(self, body: Body, targets: np.ndarray, threads: int, growth: GrowthPlan | None = None,
                     contacts: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        c, datas = self._datas(body, threads)
        m = c.model
        d = datas[0]
        self.reset_data(c, d)
        init = np.empty(mujoco.mj_stateSize(m, _FULL))
        mujoco.mj_getState(m, d, init, _FULL)
        p = len(targets)
        control = self._controls(c, targets, growth)
        initial = np.tile(init, (p, 1))
        if growth is not None:  # full physics state: [time, qpos, qvel, ...]
            initial[:, 1 : 1 + m.nq] = self._start_qpos(c, growth)
        pool = self._pool(threads)
        state, sensordata = pool.rollout(
            m, datas[:threads], initial, control,
            control_spec=_CTRL, initial_warmstart=np.zeros((p, m.nv)),
        )
        if contacts is not None:  # the touch sensors after each physics step, the preroll's left out
            contacts[:] = sensordata[:, self.episode.preroll_steps:, : len(body.links)] > 0
        # State layout: [time, qpos, qvel, ...]; a diverged rollout repeats its last state.
        time = state[:, :, 0]
        qpos = state[:, :, 1 : 1 + m.nq]
        ok = np.all(np.diff(time, axis=1) > 0, axis=1) & (time[:, 0] > 0)
        # The height is checked after each control step, as the other paths do.
        sub, pre = self.episode.substeps, self.episode.preroll_steps
        ok &= np.all(qpos[:, pre + sub - 1 :: sub, c.root_qpos + 2] < self.config.max_height, axis=1)
        roots = None
        if wants_root_path(self.episode):
            r = c.root_qpos
            roots = np.concatenate([self._start_roots(c, growth, p)[:, None],
                                    qpos[:, pre + sub - 1 :: sub, r : r + 7]], axis=1)
        return qpos[:, -1].copy(), ok, roots

    def _pool(self, threads: int) -> mujoco.rollout.Rollout:
        # nthread=0 runs on the calling thread; a pool is kept per thread count.
        pool = self._pools.get(threads)
        if pool is None:
            pool = mujoco.rollout.Rollout(nthread=0 if threads == 1 else threads)
            self._pools[threads] = pool
        return pool

    def _run_batch(self, body: Body, targets: np.ndarray, threads: int, growth: GrowthPlan | None = None,
                   contacts: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        from mujoco import batch as mjbatch

        c = self.compiled(body)
        p, k, a = targets.shape
        b = mjbatch.Batch(c.model, nsim=p, nthread=threads)
        b.reset(stage=mujoco.mjtStage.mjSTAGE_NONE)
        qpos, ctrl = b.bind("qpos"), b.bind("ctrl")
        qpos[:] = c.initial_qpos if growth is None else self._start_qpos(c, growth)
        ctrl[:] = c.initial_ctrl
        ok = np.ones(p, dtype=bool)
        top = np.zeros(p)
        root_z = c.root_qpos + 2
        g = len(c.growth_qpos)
        if growth is not None:
            self._check_growth(c, growth, p)
        if self.episode.preroll_steps:
            ctrl[:] = self._preroll_ctrl(c, growth, p)
            try:
                b.step(nstep=self.episode.preroll_steps)
            except mjbatch.SimulationError as err:
                ok[err.ids] = False
        sub = self.episode.substeps
        touch = b.bind("sensordata") if contacts is not None else None
        roots = [self._start_roots(c, growth, p)] if wants_root_path(self.episode) else None
        for step in range(k):
            ctrl[:, :a] = targets[:, step]
            if growth is not None:
                ctrl[:, a : a + g] = growth.setpoints[:, step]
            # With contacts, one physics step at a time (the same steps as nstep=substeps).
            for i in range(1 if touch is None else sub):
                try:
                    b.step(nstep=sub if touch is None else 1)
                except mjbatch.SimulationError as err:  # MuJoCo raised in some episodes
                    ok[err.ids] = False
                if touch is not None:
                    contacts[:, step * sub + i] = touch[:, : len(body.links)] > 0
            np.maximum(top, qpos[:, root_z], out=top)
            if roots is not None:
                roots.append(qpos[:, c.root_qpos : c.root_qpos + 7].copy())
        ok &= b.warning[:, :, 1].sum(axis=1) == 0
        ok &= top < self.config.max_height
        return qpos.copy(), ok, (None if roots is None else np.stack(roots, axis=1))

    def _run_python(self, body: Body, targets: np.ndarray, growth: GrowthPlan | None = None,
                    contacts: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        c, datas = self._datas(body, 1)
        d = datas[0]
        p, k, a = targets.shape
        out = np.empty((p, c.model.nq))
        ok = np.ones(p, dtype=bool)
        roots = np.empty((p, k + 1, 7)) if wants_root_path(self.episode) else None
        for i in range(p):
            one = None if growth is None else growth.part(i, i + 1)
            poses = None if roots is None else []
            out[i], ok[i] = self._episode(c, d, lambda step, obs, i=i: targets[i, step], growth=one,
                                          contacts=None if contacts is None else contacts[i], roots=poses)
            if roots is not None:
                roots[i] = padded_path(poses, k)
        return out, ok, roots

    def _episode(self, c: Compiled, d: mujoco.MjData, policy: Policy, record=None,
                 growth: GrowthPlan | None = None, contacts: np.ndarray | None = None,
                 roots: list | None = None) -> tuple[np.ndarray, bool]:
        """One episode in Python; ``record(d)`` is called at the start and after each step;
        ``growth`` is a one-episode plan; ``contacts`` [physics_steps, links], if given, gets
        the touch sensors after every physics step; ``roots`` (a list) gets the root's pose at
        the start and after each step."""
        m = c.model
        if growth is not None:
            self._check_growth(c, growth, 1)
        self.reset_data(c, d, growth)
        a = c.n_controls
        g = len(c.growth_qpos)
        top = -np.inf
        root_z = c.root_qpos + 2
        if record is not None:
            record(d)
        r = c.root_qpos
        if roots is not None:
            roots.append(d.qpos[r : r + 7].copy())
        if self.episode.preroll_steps:
            d.ctrl[:] = self._preroll_ctrl(c, growth, 1)[0]
            mujoco.mj_step(m, d, nstep=self.episode.preroll_steps)
        for step in range(self.episode.control_steps):
            d.ctrl[:a] = policy(step, d.qpos[c.control_qpos].copy())
            if growth is not None:
                d.ctrl[a : a + g] = growth.setpoints[0, step]
            if contacts is None:
                mujoco.mj_step(m, d, nstep=self.episode.substeps)
            else:  # one physics step at a time: the same steps as nstep=substeps
                sub, links = self.episode.substeps, contacts.shape[1]
                for i in range(sub):
                    mujoco.mj_step(m, d)
                    contacts[step * sub + i] = d.sensordata[:links] > 0
            top = max(top, d.qpos[root_z])
            if record is not None:
                record(d)
            if roots is not None:
                roots.append(d.qpos[r : r + 7].copy())
        ok = sum(w.number for w in d.warning) == 0 and top < self.config.max_height
        return d.qpos.copy(), bool(ok)

    # -- trajectories and closed loop -----------------------------------------------------

    def trajectory(self, body: Body, targets: np.ndarray, growth: GrowthPlan | None = None) -> Trajectory:
        """Box-centre positions and (w, x, y, z) orientations of every link at each step
        (``growth``: the episode's own growth plan)."""
        targets = self._check_targets(np.asarray(targets)[None])[0]
        c, datas = self._datas(body, 1)
        d = datas[0]
        pos, quat, front = [], [], []

        def record(d: mujoco.MjData) -> None:
            # mj_step leaves poses one substep behind; kinematics of the current state only
            # fills derived fields the next step recomputes, so the episode is unchanged.
            mujoco.mj_kinematics(c.model, d)
            pos.append(d.geom_xpos[c.link_geoms].copy())
            quat.append(d.xquat[c.link_bodies].copy())
            front.append(d.site_xpos[c.front_site].copy())

        self._episode(c, d, lambda step, obs: targets[step], record, growth)
        return Trajectory(
            link_names=[link.name for link in body.links],
            times=np.arange(len(pos)) * self.episode.control_dt,
            positions=np.array(pos),
            quaternions=np.array(quat),
            front=np.array(front),
        )

    def simulate_policy(self, body: Body, policy: Policy, growth: GrowthPlan | None = None) -> BatchResult:
        """One closed-loop episode: ``policy(k, controlled joint positions) -> targets``."""
        c, datas = self._datas(body, 1)

        def safe(step: int, obs: np.ndarray) -> np.ndarray:
            out = np.asarray(policy(step, obs), dtype=np.float64).reshape(c.n_controls)
            return out

        contacts = self.no_contacts(1, len(body.links)) if self.contacts else None
        poses = [] if wants_root_path(self.episode) else None
        qpos_end, ok = self._episode(c, datas[0], safe, growth=growth,
                                     contacts=None if contacts is None else contacts[0], roots=poses)
        roots = None if poses is None else padded_path(poses, self.episode.control_steps)[None]
        return self._result(body, qpos_end[None], np.array([ok]), growth, roots, contacts)

    def probe_joint(self, body: Body, joint_name: str, targets: np.ndarray) -> JointProbe:
        """One episode recording ``joint_name``'s position and servo force every physics step
        (the preroll's steps first, at zero targets)."""
        targets = self._check_targets(np.asarray(targets)[None])[0]
        c, datas = self._datas(body, 1)
        m, d = c.model, datas[0]
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint_name)
        aid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, joint_name)
        if jid < 0 or aid < 0:
            raise KeyError(f"{joint_name}: no such actuated joint in {body.name}")
        adr, dof = m.jnt_qposadr[jid], m.jnt_dofadr[jid]
        pre = self.episode.preroll_steps
        n = pre + self.episode.physics_steps
        times, positions, efforts = np.empty(n), np.empty(n), np.empty(n)
        self.reset_data(c, d)
        a = c.n_controls
        for i in range(n):
            d.ctrl[:a] = 0.0 if i < pre else targets[(i - pre) // self.episode.substeps]
            mujoco.mj_step(m, d)
            # qfrc_actuator (every actuator on the joint, after the joint's actfrcrange) was
            # computed in this step, from the state before integration.
            times[i], positions[i], efforts[i] = d.time, d.qpos[adr], d.qfrc_actuator[dof]
        return JointProbe(times=times, positions=positions, efforts=efforts)

    def export(self, body: Body, fmt: str = "mjcf", source: str | None = None) -> str:
        """``body``'s model as an MJCF file's text, bitwise the model its episodes run on
        (:mod:`~.export`); ``source`` is named in the file's comment."""
        if fmt not in self.export_formats:
            raise ValueError(f"{fmt}: MuJoCo exports {', '.join(self.export_formats)}")
        if self.config.inertia == "given" and body.balanced() is not body:
            raise ConfigError("sim.inertia=given: the links' moments break the triangle inequality, which "
                              "MuJoCo's compiler refuses, so no MJCF file can carry them; export with "
                              "sim.inertia=balanced")
        from .export import to_mjcf

        return to_mjcf(body, self.config, self.episode, source)

    def model_mass(self, body: Body) -> float:
        """Total mass of the compiled model (kg)."""
        model = self.compiled(body).model
        return float(model.body_mass.sum())

    def model_inertia(self, body: Body) -> np.ndarray:
        """[L, 3] principal moments of every link as the compiled model holds them (``sim.inertia``)."""
        c = self.compiled(body)
        return np.array(c.model.body_inertia[c.link_bodies], dtype=float)

    def close(self) -> None:
        for pool in self._pools.values():
            pool.close()
        self._pools.clear()
        self._cache.clear()
        self._last = (None, None)

    @staticmethod
    def engine_version() -> str:
        return mujoco.__version__
