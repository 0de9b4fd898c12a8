"""The MuJoCo backend against the real engine (mujoco-core): geometry, servos, repeatability,
the batch paths' bitwise equality, stability and a walking gait."""
from __future__ import annotations

import subprocess
import sys
from dataclasses import fields

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from morphdev.config import ConfigError  # noqa: E402
from morphdev.episode import EpisodeConfig, fitness_from  # noqa: E402
from morphdev.plugins import get_registry  # noqa: E402
from morphdev_plugins.mujoco.config import MujocoConfig  # noqa: E402
from tests.conftest import shipped_option  # noqa: E402

LEGS = {"quadruped": 4, "octopod": 8}


def morphology(legs: int):
    return get_registry().build("morphology", "legged", {"legs": legs})


def simulator(episode: EpisodeConfig | None = None, **config):
    return get_registry().build("simulator", "mujoco", config, prefix="sim", episode=episode or EpisodeConfig())


@pytest.fixture(scope="module")
def sim():
    s = simulator()
    yield s
    s.close()


def random_targets(body, n: int, seed: int = 0, steps: int = 30) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return body.targets_from_unit(rng.uniform(0.0, 1.0, (n, steps, body.n_controls)))


def trot(body, steps: int = 30, period: float = 6.0, amplitude: float = 0.6, direction: float = 1.0) -> np.ndarray:
    """Diagonal legs in phase; a foot pushes backwards on the ground and is lifted going forward."""
    from morphdev.testing.gaits import trot as gait

    return gait(body, steps, period=period, swing=amplitude, lift=amplitude, direction=direction)


def test_registered_config_and_yaml_match():
    entry = get_registry().entry("simulator", "mujoco")
    assert entry.config is MujocoConfig
    shipped = shipped_option("sim", "mujoco")
    assert shipped.pop("name") == "mujoco"
    defaults = MujocoConfig()
    assert shipped == {f.name: getattr(defaults, f.name) for f in fields(MujocoConfig)}
    with pytest.raises(ConfigError, match="sim.integrator"):
        simulator(integrator="verlet")
    with pytest.raises(ConfigError, match="sim.prismatic_kp"):
        simulator(prismatic_kp=-1.0)


@pytest.mark.slow
def test_import_is_lazy_and_version_reported(sim):
    code = "import sys, morphdev_plugins.mujoco; assert 'mujoco' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
    assert sim.engine_version() == mujoco.__version__
    assert sim.native_batch and sim.deterministic == "bitwise"


@pytest.mark.parametrize("legs", LEGS.values())
def test_compiled_mass_and_start_pose(sim, legs):
    body = morphology(legs).body(0.5)
    assert sim.model_mass(body) == pytest.approx(body.total_mass, abs=1e-12)
    c = sim.compiled(body)
    assert sim.compiled(body) is c  # cached by the body's structure
    joints = body.n_controls + len(body.growth_joints)
    assert c.model.nu == 2 * joints  # V-REP servo: a target actuator and a damper per joint
    d = mujoco.MjData(c.model)
    sim.reset_data(c, d)
    assert d.qpos[c.root_qpos + 2] == body.start_height
    assert np.all(d.qpos[c.growth_qpos] == body.extension)
    assert np.all(d.ctrl[body.n_controls:joints] == body.extension)
    # The scenes' inertia violates A + B >= C; MuJoCo balances it to the mean of the three.
    link = body.link("leg0l_tibia")
    bid = c.link_bodies[[li.name for li in body.links].index(link.name)]
    assert np.allclose(c.model.body_inertia[bid], np.mean(link.inertia))


def test_box_inertia_is_the_solid_box(sim):
    body = get_registry().build("morphology", "legged", {"legs": 4, "inertia": "box"}).body(0.5)
    c = sim.compiled(body)
    link = body.link("leg0l_tibia")
    w, t, length = link.size
    bid = c.link_bodies[[li.name for li in body.links].index(link.name)]
    expect = link.mass / 12 * np.array([t**2 + length**2, w**2 + length**2, w**2 + t**2])
    assert np.allclose(np.sort(c.model.body_inertia[bid]), np.sort(expect))
    assert c.model.nu == 2 * (body.n_controls + len(body.growth_joints))


def test_explicit_physical_inertia_is_kept_exactly(sim):
    import dataclasses

    body = morphology(4).body(0.0)
    links = list(body.links)
    i = [li.name for li in links].index("leg0l_femur")
    links[i] = dataclasses.replace(links[i], inertia=(3e-4, 2e-4, 1.5e-4))
    body = dataclasses.replace(body, links=tuple(links))
    c = sim.compiled(body)
    assert np.allclose(c.model.body_inertia[c.link_bodies[i]], (3e-4, 2e-4, 1.5e-4))


@pytest.mark.parametrize("name", LEGS)
@pytest.mark.parametrize("stage", [0.0, 1.0])
def test_standing_height_with_zero_targets(name, stage):
    morph = morphology(LEGS[name])
    body = morph.body(stage)
    s = simulator(EpisodeConfig(control_steps=10))  # 1 s
    traj = s.trajectory(body, np.zeros((10, body.n_controls)))
    height = traj.positions[-1, 0, 2]
    # conformance asks 5 mm; the stiff prismatic servo holds within ~0.5 mm (docs/backends.md)
    assert abs(height - morph.standing_height(stage)) < 1.5e-3
    # and it is calm, not hopping: the last 0.3 s move the body by less than 0.1 mm
    assert np.ptp(traj.positions[-4:, 0, 2]) < 1e-4


@pytest.mark.parametrize("kind", ["swing", "lift"])
def test_45_degree_step_and_effort_caps(sim, kind):
    body = morphology(4).body(1.0)
    targets = np.zeros((30, body.n_controls))
    targets[3:] = np.where([j.name.endswith(kind) for j in body.controlled], np.pi / 4, 0.0)
    name = f"leg0l_{kind}"
    probe = sim.probe_joint(body, name, targets)
    start = 3 * sim.episode.control_dt
    reached = probe.times[probe.positions >= 0.9 * np.pi / 4]
    assert reached.size and reached[0] - start <= 0.25
    assert np.max(np.abs(probe.efforts)) <= 2.5 + 1e-9
    grow = sim.probe_joint(body, "leg0l_extend", targets)
    assert np.max(np.abs(grow.efforts)) <= 50.0 + 1e-9
    # every actuator, over a random episode, stays within its cap (forcerange)
    c = sim.compiled(body)
    d = mujoco.MjData(c.model)
    sim.reset_data(c, d)
    joints = body.controlled + body.growth_joints
    caps = np.array([j.max_effort for j in joints])
    dofs = [c.model.jnt_dofadr[mujoco.mj_name2id(c.model, mujoco.mjtObj.mjOBJ_JOINT, j.name)] for j in joints]
    for row in random_targets(body, 1, seed=3)[0]:
        d.ctrl[: body.n_controls] = row
        for _ in range(sim.episode.substeps):
            mujoco.mj_step(c.model, d)
            # the joint's total actuator force (target actuator + damper, after actfrcrange)
            assert np.all(np.abs(d.qfrc_actuator[dofs]) <= caps + 1e-9)


def test_same_controls_twice_bitwise(sim):
    body = morphology(4).body(0.3)
    targets = random_targets(body, 4, seed=1)
    a = sim.simulate_batch(body, targets, threads=1)
    b = sim.simulate_batch(body, targets, threads=1)
    assert np.array_equal(a.front_end, b.front_end) and np.array_equal(a.unstable, b.unstable)


@pytest.mark.slow
@pytest.mark.parametrize("legs", LEGS.values())
def test_batch_paths_bitwise_equal(legs):
    body = morphology(legs).body(0.7)
    targets = random_targets(body, 6, seed=legs)
    s = simulator()
    results = {}
    for path, threads in (("python", 1), ("rollout", 1), ("rollout", 2), ("batch", 1), ("batch", 2)):
        s.config.batch_path = path
        results[path, threads] = s.simulate_batch(body, targets, threads=threads)
    ref = results["python", 1]
    assert not ref.unstable.any()
    for key, r in results.items():
        assert np.array_equal(r.front_end, ref.front_end), key
        assert np.array_equal(r.front_start, ref.front_start), key
    # the recording path and the closed-loop path run the same physics
    traj = s.trajectory(body, targets[2])
    assert np.array_equal(traj.front[-1], ref.front_end[2])
    assert np.array_equal(traj.front[0], ref.front_start[2])
    assert traj.positions.shape == (31, len(body.links), 3) and traj.quaternions.shape == (31, len(body.links), 4)
    assert np.allclose(np.linalg.norm(traj.quaternions, axis=-1), 1.0)
    closed = s.simulate_policy(body, lambda k, obs: targets[2, k])
    assert np.array_equal(closed.front_end[0], ref.front_end[2])
    s.close()


@pytest.mark.slow
def test_random_controls_never_nan(sim):
    body = morphology(4).body(1.0)
    raw = sim.simulate_batch(body, random_targets(body, 100, seed=7), threads=2)
    fitness, unstable = fitness_from(raw.front_start, raw.front_end, raw.unstable, sim.episode)
    assert np.all(np.isfinite(fitness))
    assert not unstable.any()


def test_trot_walks_forward(sim):
    body = morphology(4).body(1.0)
    targets = np.stack([trot(body), trot(body, direction=-1.0), np.zeros((30, body.n_controls))])
    raw = sim.simulate_batch(body, targets, threads=1)
    fitness, unstable = fitness_from(raw.front_start, raw.front_end, raw.unstable, sim.episode)
    assert not unstable.any()
    forward, backward, still = fitness
    assert forward > 0.3 and backward < -0.3  # measured ~0.42 and ~-0.43 m in 3 s
    assert abs(still) < 0.01
    # roughly straight: the scenes' lift axes are not mirrored (-x on every leg), so one
    # lift target moves a right foot outward and a left foot inward: it drifts ~0.17 m
    assert abs(raw.front_end[0, 1] - raw.front_start[0, 1]) < 0.25


@pytest.mark.slow
@pytest.mark.parametrize("path", ["rollout", "batch", "python"])
def test_blow_ups_are_unstable_not_exceptions(path):
    body = morphology(4).body(1.0)
    targets = random_targets(body, 3, seed=2)
    targets[1, 5, 3] = np.nan  # a broken controller
    s = simulator(batch_path=path)
    raw = s.simulate_batch(body, targets, threads=2)
    assert raw.unstable.tolist() == [False, True, False]
    fitness, unstable = fitness_from(raw.front_start, raw.front_end, raw.unstable, s.episode)
    assert fitness[1] == s.episode.unstable_fitness and np.isfinite(fitness).all()
    # stiff, barely damped contacts under RK4 explode within a fraction of a second
    boom = simulator(batch_path=path, integrator="rk4", contact_timeconst=1e-5, contact_dampratio=0.01)
    raw = boom.simulate_batch(body, targets, threads=2)
    assert raw.unstable.all() and np.isnan(raw.front_end).all()
    closed = boom.simulate_policy(body, lambda k, obs: targets[0, k])
    assert closed.unstable.tolist() == [True]
