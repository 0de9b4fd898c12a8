"""The limit: each engine's own stepping loop on the backend's compiled model, no framework.

Every raw loop runs the same episodes as the framework (the same targets [P, K, A], several
controllers) on the model the backend compiled, with only the engine calls an episode needs:
reset, step the episode's preroll at zero targets (``episode.preroll_steps``, none by default),
set the servo targets once per control step, step ``substeps`` times. For the
engine's own 2-process scaling, :func:`parallel` runs the same raw loop in two spawned
processes at once (started together behind a barrier).

The loops read a few of the backends' internals (compiled models, gains): a benchmark may,
a plugin may not.
"""
from __future__ import annotations

import dataclasses
import math
import time
from multiprocessing import get_context

import numpy as np

from morphdev.body import Body
from morphdev.episode import EpisodeConfig
from morphdev.evaluator import SimulatorSpec


def mujoco_python(sim, body: Body, targets: np.ndarray) -> None:
    """A Python ``mj_step`` loop, one thread."""
    import mujoco

    c = sim.compiled(body)
    m = c.model
    d = mujoco.MjData(m)
    a, sub, pre = targets.shape[2], sim.episode.substeps, sim.episode.preroll_steps
    for rows in targets:
        mujoco.mj_resetData(m, d)
        d.qpos[:] = c.initial_qpos
        d.ctrl[:] = c.initial_ctrl
        if pre:
            mujoco.mj_step(m, d, nstep=pre)
        for target in rows:
            d.ctrl[:a] = target
            mujoco.mj_step(m, d, nstep=sub)


def mujoco_rollout(sim, body: Body, targets: np.ndarray, threads: int, pool=None) -> np.ndarray:
    """``mujoco.rollout`` over the whole control array on ``threads`` threads; final qpos [P, nq].

    ``pool`` is a ``mujoco.rollout.Rollout`` of ``threads`` threads to reuse (a caller running
    many batches keeps one, as the backend does); without it one is made for this call.
    """
    import mujoco
    import mujoco.rollout

    c = sim.compiled(body)
    m = c.model
    datas = [mujoco.MjData(m) for _ in range(threads)]
    d = datas[0]
    mujoco.mj_resetData(m, d)
    d.qpos[:] = c.initial_qpos
    d.ctrl[:] = c.initial_ctrl
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    init = np.empty(mujoco.mj_stateSize(m, full))
    mujoco.mj_getState(m, d, init, full)
    p, k, a = targets.shape
    ctrl = np.empty((p, k, m.nu))
    ctrl[:, :, :a] = targets
    ctrl[:, :, a:] = c.initial_ctrl[a:]
    ctrl = np.repeat(ctrl, sim.episode.substeps, axis=1)
    if sim.episode.preroll_steps:  # the preroll's steps first: controlled targets 0, growth held
        ctrl = np.concatenate([np.broadcast_to(c.initial_ctrl, (p, sim.episode.preroll_steps, m.nu)), ctrl], axis=1)

    def run(pool) -> np.ndarray:
        """The rollout on ``pool``; the final qpos of every episode."""
        state, _ = pool.rollout(m, datas, np.tile(init, (p, 1)), ctrl, control_spec=mujoco.mjtState.mjSTATE_CTRL,
                                initial_warmstart=np.zeros((p, m.nv)))
        return state[:, -1, 1 : 1 + m.nq]  # state layout: [time, qpos, qvel, ...]

    if pool is not None:
        return run(pool)
    with mujoco.rollout.Rollout(nthread=0 if threads == 1 else threads) as pool:
        return run(pool)


def pybullet_loop(sim, body: Body, targets: np.ndarray) -> None:
    """restoreState, then per control step one motor-array call and ``substeps`` steps."""
    p, cid = sim._p, sim._cid
    m = sim._load(body)
    n, g = len(m.control), len(m.growth)
    sub = sim.episode.substeps
    vgain = sim.config.velocity_gain
    for rows in targets:
        p.restoreState(m.state, physicsClientId=cid)
        if g:
            p.setJointMotorControlArray(m.uid, m.growth, p.POSITION_CONTROL, targetPositions=[body.extension] * g,
                                        targetVelocities=[0.0] * g, forces=m.growth_effort,
                                        positionGains=[sim._kp_pri] * g, velocityGains=[vgain] * g,
                                        physicsClientId=cid)
        for target in [None] * bool(sim.episode.preroll_steps) + list(rows):
            p.setJointMotorControlArray(m.uid, m.control, p.POSITION_CONTROL,
                                        targetPositions=[0.0] * n if target is None else target.tolist(),
                                        targetVelocities=[0.0] * n, forces=m.control_effort,
                                        positionGains=[sim._kp_rev] * n, velocityGains=[vgain] * n,
                                        physicsClientId=cid)
            for _ in range(sim.episode.preroll_steps if target is None else sub):
                p.stepSimulation(physicsClientId=cid)


def dart_loop(sim, body: Body, targets: np.ndarray) -> None:
    """The backend's reset, then a servo command and ``world.step`` per physics step.

    DART's servos are velocity servos whose P law runs in Python each step, so that law is
    part of the engine's own loop here too.
    """
    cb = sim.compiled(body)
    robot, world = cb.robot, cb.world
    gain = np.zeros(robot.getNumDofs())
    gain[cb.control_dofs] = sim.config.servo_gain
    gain[cb.growth_dofs] = sim.config.growth_gain
    sub = sim.episode.substeps
    for rows in targets:
        sim._reset(cb)
        setpoint = cb.q0.copy()
        q = robot.getPositions()
        for target in [None] * bool(sim.episode.preroll_steps) + list(rows):
            setpoint[cb.control_dofs] = 0.0 if target is None else target
            for _ in range(sim.episode.preroll_steps if target is None else sub):
                robot.setCommands(gain * (setpoint - q))
                world.step(False)
                q = robot.getPositions()


def ode_loop(sim, body: Body, targets: np.ndarray) -> np.ndarray:
    """The backend's world built afresh per episode (as it does), then per physics step the
    V-REP servo's velocity per joint, each link's box against the floor, ``dWorldQuickStep``
    and emptying the contact group: the calls an ODE episode needs, through the same ctypes
    binding, without the framework's checks (targets' range, speeds, blow-ups).

    ODE's velocity motor takes the servo law's velocity each step, so that law is part of the
    engine's own loop here, as for DART. Returns every episode's final front point [P, 3].
    """
    import ctypes

    from morphdev_plugins.ode import binding as B

    lib, c, ep = sim._lib, sim.config, sim.episode
    m = sim._model(body)
    gain, dt = c.servo_p / float(ep.physics_dt), float(ep.physics_dt)
    nc = len(m.control)
    size, offset, nmax = ctypes.sizeof(B.dContact), B.dContact.geom.offset, c.max_contacts
    base = ctypes.addressof(m.contacts)
    step = lib.dWorldQuickStep if c.solver == "quickstep" else lib.dWorldStep
    ends = np.zeros((len(targets), 3))
    for e, rows in enumerate(targets):
        w = sim._build(m, body.start_height, body.growth_setpoints)
        servos = []
        for k in m.control + m.growth:
            joint = m.joints[k][2]
            rev = joint.kind == "revolute"
            servos.append((w.joints[k], lib.dJointGetHingeAngle if rev else lib.dJointGetSliderPosition,
                           lib.dJointSetHingeParam if rev else lib.dJointSetSliderParam, float(joint.max_velocity)))
        # a box whose centre is above its half diagonal cannot touch the floor (as the backend skips it)
        pairs = [(lib.dBodyGetPosition(b), 0.5 * math.sqrt(sum(v * v for v in m.links[i][2])), g, b,
                  base + i * nmax * size) for i, (g, b) in enumerate(zip(w.geoms, w.bodies))]
        target = [0.0] * nc + [float(v) for v in body.growth_setpoints]
        for row in [None] * bool(ep.preroll_steps) + list(rows):
            if row is not None:
                target[:nc] = [float(v) for v in row]
            for _ in range(ep.preroll_steps if row is None else ep.substeps):
                for i, (j, get, put, vmax) in enumerate(servos):
                    put(j, B.dParamVel, min(vmax, max(-vmax, gain * (target[i] - get(j)))))
                for at, reach, g, b, slot in pairs:
                    if at[2] <= reach:
                        for s in range(lib.dCollide(g, w.plane, nmax, slot + offset, size)):
                            lib.dJointAttach(lib.dJointCreateContact(w.world, w.group, slot + s * size), b, None)
                step(w.world, dt)
                lib.dJointGroupEmpty(w.group)
        ends[e] = sim._front(w, m)
        w.destroy()
    return ends


def loops(engine: str) -> dict:
    """The raw loops of ``engine``: {label: (function(sim, body, targets), threads)}."""
    if engine == "mujoco":
        return {
            "python mj_step": (mujoco_python, 1),
            "rollout 1 thread": (lambda s, b, t: mujoco_rollout(s, b, t, 1), 1),
            "rollout 2 threads": (lambda s, b, t: mujoco_rollout(s, b, t, 2), 2),
        }
    if engine == "pybullet":
        return {"step loop": (pybullet_loop, 1)}
    if engine == "dart":
        return {"step loop": (dart_loop, 1)}
    if engine == "ode":
        return {"step loop": (ode_loop, 1)}
    raise ValueError(f"no raw loop for {engine}")


def single_loop(engine: str):
    """The raw loop run in each of the two parallel processes (the 1-thread Python loop)."""
    return {"mujoco": mujoco_python, "pybullet": pybullet_loop, "dart": dart_loop, "ode": ode_loop}[engine]


def time_loop(fn, sim, body: Body, targets: np.ndarray) -> float:
    """Seconds for the raw loop ``fn`` over every row of ``targets`` (model compiled first)."""
    fn(sim, body, targets[:1])  # compile and warm the model outside the timing
    t0 = time.perf_counter()
    fn(sim, body, targets)
    return time.perf_counter() - t0


def _child(engine: str, spec: dict, body: Body, targets: np.ndarray, barrier, out) -> None:
    sim = SimulatorSpec(**spec).build()
    fn = single_loop(engine)
    fn(sim, body, targets[:1])
    barrier.wait(timeout=120)
    t0 = time.perf_counter()
    fn(sim, body, targets)
    out.put(time.perf_counter() - t0)
    sim.close()


def parallel(engine: str, episode: EpisodeConfig, body: Body, targets: np.ndarray, processes: int = 2) -> float:
    """Episodes/s of ``processes`` raw loops running at once, each over all of ``targets``."""
    ctx = get_context("spawn")
    spec = dataclasses.asdict(SimulatorSpec(engine, {}, dataclasses.asdict(episode)))
    barrier, out = ctx.Barrier(processes), ctx.Queue()
    procs = [ctx.Process(target=_child, args=(engine, spec, body, targets, barrier, out), daemon=True)
             for _ in range(processes)]
    for proc in procs:
        proc.start()
    try:
        times = [out.get(timeout=600) for _ in procs]
    finally:
        for proc in procs:
            proc.join(timeout=10)
            if proc.exitcode is None:
                proc.kill()
                proc.join()
    return processes * len(targets) / max(times)
