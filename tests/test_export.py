"""``python -m morphdev.export``: the files load in their engines and run the framework's episode.

MJCF: the loaded file is the backend's compiled model field for field (tuned V-REP gains
included), its keyframe is the start state, and a plain ``mj_step`` loop on it ends where
``simulate_batch`` does, bit for bit. URDF: pybullet loads it with the body's links, joints,
limits and masses, and following its comment (the settings the backend makes after loading)
gives the backend's episode bit for bit.
"""
from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

from morphdev.experiment import plan
from morphdev.export import main
from morphdev.plugins import get_registry
from morphdev.replay import compose_config
from morphdev.testing.gaits import trot

mujoco = pytest.importorskip("mujoco")

# Model fields a keyframe, custom numerics and the names of both add to the exported file.
_EXTRA = re.compile(r"^(key_|numeric_|name_keyadr|name_numericadr|names|names_map|nnames|nnumeric|nkey)")


def _setup(overrides: list[str], stage: float):
    """The plan, body and a fresh simulator of the composed config."""
    p = plan(compose_config(overrides))
    body = get_registry().entry("morphology", p.names["morph"]).factory(p.configs["morph"]).body(stage)
    return p, body, p.spec().build()


def _export(tmp_path, *args: str):
    out = tmp_path / "model.file"
    assert main([*args, "--out", str(out)]) == 0
    return out


MJCF_CASES = [
    (["morph=quadruped"], 0.5),  # the authors' quadruped, V-REP servo: per-joint tuned gains
    (["morph=octopod", "sim.servo=pd"], 0.0),
    (["morph=hexapod", "morph.layout=compact"], 1.0),
]


@pytest.mark.slow
@pytest.mark.parametrize("overrides,stage", MJCF_CASES)
def test_mjcf_is_the_backends_model(tmp_path, overrides, stage):
    out = _export(tmp_path, "--format", "mjcf", *overrides, f"stage={stage}")
    m = mujoco.MjModel.from_xml_path(str(out))
    _, body, sim = _setup(["sim=mujoco", *overrides], stage)
    try:
        c = sim.compiled(body)
        ref = c.model
        differ = [name for name in dir(ref) if not name.startswith("_") and not _EXTRA.match(name)
                  and isinstance(getattr(ref, name), np.ndarray)
                  and not np.array_equal(getattr(ref, name), getattr(m, name))]
        assert differ == []
        assert (m.opt.timestep, m.opt.integrator, m.opt.iterations, m.opt.cone) == \
               (ref.opt.timestep, ref.opt.integrator, ref.opt.iterations, ref.opt.cone)
        if sim.config.servo == "vrep":
            # The gains of the episodes are the tuned ones, not the unit gains the spec built.
            assert not np.array_equal(m.actuator_gainprm, c.unit_gainprm)

        # The keyframe reset is the framework's start state, every physics field of it.
        full = mujoco.mjtState.mjSTATE_FULLPHYSICS
        d, dref = mujoco.MjData(m), mujoco.MjData(ref)
        mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "start"))
        sim.reset_data(c, dref)
        state, state_ref = (np.empty(mujoco.mj_stateSize(m, full)) for _ in range(2))
        mujoco.mj_getState(m, d, state, full)
        mujoco.mj_getState(ref, dref, state_ref, full)
        assert np.array_equal(state, state_ref)
        assert d.qpos[2] == body.start_height
    finally:
        sim.close()


@pytest.mark.slow
@pytest.mark.parametrize("overrides,stage", MJCF_CASES[:2])
def test_mjcf_open_loop_episode_matches_simulate_batch(tmp_path, overrides, stage):
    out = _export(tmp_path, *overrides, f"stage={stage}")  # mjcf: the default backend's format
    m = mujoco.MjModel.from_xml_path(str(out))
    steps, substeps, controls = (int(m.numeric(n).data[0]) for n in ("control_steps", "substeps", "controls"))
    _, body, sim = _setup(overrides, stage)
    try:
        assert (steps, substeps, controls) == (sim.episode.control_steps, sim.episode.substeps, body.n_controls)
        targets = trot(body, steps)
        # The engine alone on the file: reset to the keyframe, hold each step's targets.
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, 0)
        for row in targets:
            d.ctrl[:controls] = row
            mujoco.mj_step(m, d, nstep=substeps)
        mujoco.mj_kinematics(m, d)
        front = d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "front")]
        boxes = d.geom_xpos[[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{l.name}_box") for l in body.links]]

        result = sim.simulate_batch(body, targets[None])
        assert not result.unstable[0]
        assert np.linalg.norm(result.front_end[0] - result.front_start[0]) > 0.01  # the trot moved it
        assert np.array_equal(front, result.front_end[0])
        assert np.array_equal(boxes, sim.trajectory(body, targets).positions[-1])
    finally:
        sim.close()


# -- URDF -------------------------------------------------------------------------------------

def _inertia_lines(text: str) -> dict[str, tuple[float, ...]]:
    return {m.group(1): tuple(float(x) for x in m.group(2).split())
            for m in re.finditer(r"^inertia (\S+) (\S+ \S+ \S+)$", text, re.MULTILINE)}


def _raw_pybullet_episode(p, path, text, body, cfg, episode, targets):
    """The episode as the file's comment says the backend runs it, in a fresh client."""
    cid = p.connect(p.DIRECT)
    try:
        p.setTimeStep(episode.physics_dt, physicsClientId=cid)
        p.setGravity(0, 0, -cfg.gravity, physicsClientId=cid)
        p.setPhysicsEngineParameter(numSolverIterations=cfg.solver_iterations,
                                    solverResidualThreshold=cfg.solver_residual_threshold,
                                    deterministicOverlappingPairs=1, physicsClientId=cid)
        ground = p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid), physicsClientId=cid)
        p.changeDynamics(ground, -1, lateralFriction=cfg.ground_friction, restitution=0.0, physicsClientId=cid)
        uid = p.loadURDF(str(path), basePosition=(0.0, 0.0, body.start_height),
                         flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
        n = p.getNumJoints(uid, physicsClientId=cid)
        joint = {p.getJointInfo(uid, i, physicsClientId=cid)[1].decode(): i for i in range(n)}
        link = {p.getJointInfo(uid, i, physicsClientId=cid)[12].decode(): i for i in range(n)} | {body.root.name: -1}
        for i in range(-1, n):
            p.changeDynamics(uid, i, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                             lateralFriction=body.friction, restitution=0.0, physicsClientId=cid)
        for name, moments in _inertia_lines(text).items():
            p.changeDynamics(uid, link[name], localInertiaDiagonal=moments, physicsClientId=cid)
        for j in body.growth_joints:
            p.resetJointState(uid, joint[j.name], body.setpoint(j), 0.0, physicsClientId=cid)
        for row in targets:
            for j, t in [*zip(body.controlled, row), *((g, body.setpoint(g)) for g in body.growth_joints)]:
                p.setJointMotorControl2(uid, joint[j.name], p.POSITION_CONTROL, targetPosition=float(t),
                                        targetVelocity=0.0, force=j.max_effort, positionGain=cfg.servo_p,
                                        velocityGain=1.0, maxVelocity=j.max_velocity, physicsClientId=cid)
            for _ in range(episode.substeps):
                p.stepSimulation(physicsClientId=cid)
        states = p.getLinkStates(uid, [link[l.name] for l in body.links[1:]], computeForwardKinematics=1,
                                 physicsClientId=cid)
        base = p.getBasePositionAndOrientation(uid, physicsClientId=cid)[0]
        return np.array([base, *(s[0] for s in states)])
    finally:
        p.disconnect(physicsClientId=cid)


@pytest.mark.slow
def test_urdf_loads_with_the_bodys_links_joints_limits_and_masses(tmp_path):
    pybullet = pytest.importorskip("pybullet")
    out = _export(tmp_path, "--format", "urdf", "morph=quadruped", "stage=0.5")
    text = out.read_text()
    _, body, sim = _setup(["sim=pybullet", "morph=quadruped"], 0.5)
    sim.close()
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        uid = pybullet.loadURDF(str(out), flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
        infos = [pybullet.getJointInfo(uid, i, physicsClientId=cid) for i in range(pybullet.getNumJoints(uid, physicsClientId=cid))]
        by_name = {info[1].decode(): info for info in infos}
        assert sorted(by_name) == sorted(j.name for _, j in body.joints)
        kinds = {"revolute": pybullet.JOINT_REVOLUTE, "prismatic": pybullet.JOINT_PRISMATIC}
        for child, j in body.joints:
            info = by_name[j.name]
            assert (info[2], info[8], info[9], info[10]) == (kinds[j.kind], j.lower, j.upper, j.max_effort)
            assert info[11] == j.max_velocity and info[12].decode() == child.name
        assert pybullet.getBodyInfo(uid, physicsClientId=cid)[0].decode() == body.root.name
        index = {info[12].decode(): info[0] for info in infos} | {body.root.name: -1}
        masses = [pybullet.getDynamicsInfo(uid, index[l.name], physicsClientId=cid)[0] for l in body.links]
        assert masses == [l.mass for l in body.links]
    finally:
        pybullet.disconnect(physicsClientId=cid)
    # The moments set after loading are in the file: every link of the authors' robots.
    assert _inertia_lines(text) == {l.name: tuple(l.principal_inertia()) for l in body.links}


@pytest.mark.slow
def test_urdf_comment_gives_the_backends_episode(tmp_path):
    pybullet = pytest.importorskip("pybullet")
    out = _export(tmp_path, "--format", "urdf", "morph=quadruped", "stage=0.5")
    text = out.read_text()
    _, body, sim = _setup(["sim=pybullet", "morph=quadruped"], 0.5)
    try:
        cfg, episode = sim.config, sim.episode
        for said in (f"numSolverIterations={cfg.solver_iterations}", f"positionGain={cfg.servo_p!r}",
                     f"lateralFriction={cfg.ground_friction!r}", f"stepSimulation {episode.substeps} times",
                     f"basePosition=(0.0, 0.0, {body.start_height!r})"):
            assert said in text
        targets = trot(body, episode.control_steps)
        positions = sim.trajectory(body, targets).positions
        assert np.linalg.norm(positions[-1, 0] - positions[0, 0]) > 0.01  # the trot moved it
        raw = _raw_pybullet_episode(pybullet, out, text, body, cfg, episode, targets)
        assert np.array_equal(raw, positions[-1])
    finally:
        sim.close()


# -- the command line ---------------------------------------------------------------------------

@pytest.mark.parametrize("args,says", [
    (["--format", "sdf"], "--format sdf: unknown; known: mjcf (sim=mujoco), urdf (sim=pybullet)"),
    (["stage=1.5"], "stage=1.5: stage must be in [0, 1]"),
    (["stage=-0.1"], "stage=-0.1: stage must be in [0, 1]"),
    (["sim=dart", "--format", "mjcf"], "--format mjcf is written by sim=mujoco, not sim=dart"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, args, says):
    with pytest.raises(SystemExit) as stop:
        main([*args, "--out", str(tmp_path / "x.xml")])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err == f"morphdev: error: {says}\n"
    assert not (tmp_path / "x.xml").exists()


def test_unwritable_out_is_one_line_exit_2(tmp_path, capsys):
    (tmp_path / "afile").write_text("")
    for out, says in ((tmp_path, "is a directory"), (tmp_path / "afile" / "x.xml", "no such directory"),
                      (tmp_path / "missing" / "x.xml", "no such directory")):
        with pytest.raises(SystemExit) as stop:
            main(["--out", str(out)])
        assert stop.value.code == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith(f"morphdev: error: --out {out}: {says}")


@pytest.mark.slow
def test_import_loads_no_engine():
    code = "import sys, morphdev, morphdev.export; print([m for m in ('mujoco', 'pybullet', 'dartpy') if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
