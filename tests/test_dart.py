"""The DART backend on the real engine (dartpy 6.20), quadruped-sized so the file stays fast.

Repeatability is asserted within 1e-9 (DART does not promise bitwise repeats after a reset;
the backend declares ``deterministic = 1e-9``).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

pytest.importorskip("dartpy")


from morphdev.body import Body, Joint, Link  # noqa: E402
from morphdev.episode import EpisodeConfig, fitness_from  # noqa: E402
from morphdev.plugins import get_registry  # noqa: E402
from morphdev.testing.gaits import trot  # noqa: E402
from morphdev.testing.kinematics import joint_positions  # noqa: E402
from morphdev_plugins.dart.config import DartConfig  # noqa: E402
from morphdev_plugins.dart.simulator import DartSimulator  # noqa: E402
from tests.conftest import shipped_option  # noqa: E402

EP = EpisodeConfig()


@pytest.fixture(scope="module")
def quadruped():
    return get_registry().build("morphology", "legged", {"legs": 4})


@pytest.fixture(scope="module")
def sim():
    s = DartSimulator(DartConfig(), EP)
    yield s
    s.close()


def forward(result) -> np.ndarray:
    return fitness_from(result.front_start, result.front_end, result.unstable, EP)[0]


def test_registry_builds_from_the_shipped_config():
    section = shipped_option("sim", "dart")
    assert section["name"] == "dart"
    s = get_registry().build("simulator", "dart", section, prefix="sim", episode=EP)
    assert isinstance(s, DartSimulator)
    assert s.config.collision_detector == "ode"
    assert s.config.servo == "vrep" and s.config.servo_p == 0.1
    assert DartSimulator.engine_version().startswith("dartpy 6.20")
    assert DartSimulator.deterministic == 1e-9


@pytest.mark.parametrize("legs", [4, 8])
def test_mass_matches_the_description(legs):
    body = get_registry().build("morphology", "legged", {"legs": legs}).body(0.0)
    assert DartSimulator().model_mass(body) == pytest.approx(body.total_mass, rel=1e-12)


def test_world_is_cached_per_structure_and_set_per_body(quadruped):
    s = DartSimulator(DartConfig(), EP)
    a, b = quadruped.body(0.0), quadruped.body(1.0)
    world = s.compiled(a)
    assert world.q0[5] == a.start_height
    assert s.compiled(b) is world and world.q0[5] == b.start_height
    assert np.all(world.q0[world.growth_dofs] == b.extension)
    assert s.compiled(dataclasses.replace(b, friction=0.5)) is not world
    assert s.compiles == 2


@pytest.mark.slow
@pytest.mark.parametrize("stage", [0.0, 1.0])
def test_stands_at_the_predicted_height(sim, quadruped, stage):
    body = quadruped.body(stage)
    traj = sim.trajectory(body, np.zeros((EP.control_steps, body.n_controls)))
    assert traj.positions.shape == (EP.control_steps + 1, len(body.links), 3)
    assert np.allclose(np.linalg.norm(traj.quaternions, axis=-1), 1.0)
    assert traj.positions[0, 0, 2] == pytest.approx(body.start_height)
    after_1s = int(round(1.0 / EP.control_dt))
    assert abs(traj.positions[after_1s, 0, 2] - quadruped.standing_height(stage)) < 0.005
    # The growth joints hold the extension under the robot's weight.
    q = joint_positions(body, traj)
    for joint in body.growth_joints:
        assert np.max(np.abs(q[joint.name][1:] - body.extension)) < 1e-3


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_revolute_ranges_are_enforced(sim, sign):
    # grows=range_of_motion: the joints stop at the targets' span (else they turn +-pi).
    body = get_registry().build("morphology", "legged", {"legs": 4, "grows": "range_of_motion"}).body(1.0)
    lo = np.array([j.lower for j in body.controlled])
    hi = np.array([j.upper for j in body.controlled])
    targets = np.full((EP.control_steps, body.n_controls), sign * 3.0)  # beyond +-90 degrees
    q = joint_positions(body, sim.trajectory(body, targets))
    for a, joint in enumerate(body.controlled):
        assert lo[a] - 0.02 <= q[joint.name].min() and q[joint.name].max() <= hi[a] + 0.02
    # ... and the limit was actually reached (the target really was out of range).
    assert max(abs(q[j.name][-1]) for j in body.controlled) > math.radians(85)


def test_45_degree_step_within_the_torque_cap(sim, quadruped):
    # Swing and lift of one leg stepped together: the lift alone, its foot planted, stalls
    # at the 2.5 N m cap on the authors' robot (pybullet likewise).
    body = quadruped.body(0.0)
    step = math.radians(45)
    targets = np.zeros((EP.control_steps, body.n_controls))
    targets[:, :2] = step
    for joint in body.controlled[:2]:  # a swing and a lift joint
        probe = sim.probe_joint(body, joint.name, targets)
        reached = probe.times[np.argmax(probe.positions >= 0.9 * step)]
        assert probe.positions.max() >= 0.9 * step and reached <= 0.25
        assert np.max(np.abs(probe.efforts)) <= joint.max_effort * (1 + 1e-9)


@pytest.mark.slow
def test_same_controls_repeat_within_1e9(quadruped):
    body = quadruped.body(0.5)
    rng = np.random.default_rng(7)
    targets = body.targets_from_unit(rng.random((3, EP.control_steps, body.n_controls)))
    s = DartSimulator()
    first = forward(s.simulate_batch(body, targets))
    again = forward(s.simulate_batch(body, targets[::-1]))[::-1]  # other episodes in between
    fresh = forward(DartSimulator().simulate_batch(body, targets))
    assert np.max(np.abs(first - again)) <= DartSimulator.deterministic
    assert np.max(np.abs(first - fresh)) <= DartSimulator.deterministic


def test_closed_loop_path_matches_open_loop(sim, quadruped):
    body = quadruped.body(0.0)
    targets = trot(body, EP.control_steps)
    seen = []

    def policy(k, obs):
        seen.append(obs.shape)
        return targets[k]

    closed = forward(sim.simulate_policy(body, policy))
    opened = forward(sim.simulate_batch(body, targets[None]))
    assert seen[0] == (body.n_controls,) and len(seen) == EP.control_steps
    assert abs(closed[0] - opened[0]) <= DartSimulator.deterministic


@pytest.mark.parametrize("stage", [0.0, 1.0])
def test_a_forward_gait_moves_forward(sim, quadruped, stage):
    body = quadruped.body(stage)
    targets = np.stack([trot(body, EP.control_steps), trot(body, EP.control_steps, direction=-1.0)])
    fit = forward(sim.simulate_batch(body, targets))
    assert fit[0] > 0.1 and fit[1] < -0.1


@pytest.mark.slow
def test_random_controls_give_no_nan(sim, quadruped):
    rng = np.random.default_rng(0)
    for stage in (0.0, 1.0):
        body = quadruped.body(stage)
        targets = body.targets_from_unit(rng.random((6, EP.control_steps, body.n_controls)))
        result = sim.simulate_batch(body, targets)
        assert not result.unstable.any()
        assert np.isfinite(result.front_end).all()


def test_a_blow_up_is_marked_unstable_not_raised():
    # Featherweight legs with huge servos and gains: the integration really diverges. Without
    # the per-step guard ODE's collision pass would abort the process on the huge AABBs.
    morph = get_registry().build(
        "morphology", "legged", {"legs": 4, "segment_mass": 1e-4, "max_torque": 1e4, "max_force": 1e4}
    )
    body = morph.body(0.5)
    s = DartSimulator(DartConfig(servo="pd", servo_gain=1e4, growth_gain=1e4))
    targets = body.targets_from_unit(np.random.default_rng(0).random((2, EP.control_steps, body.n_controls)))
    result = s.simulate_batch(body, targets)
    assert result.unstable.all()
    fit, bad = fitness_from(result.front_start, result.front_end, result.unstable, EP)
    assert bad.all() and np.all(fit == EP.unstable_fitness)
    traj = s.trajectory(body, targets[0])  # same shape, NaN after the blow-up
    assert traj.positions.shape == (EP.control_steps + 1, len(body.links), 3)
    assert np.isnan(traj.positions[-1]).all()


@pytest.mark.slow
def test_threads_give_the_same_results(quadruped):
    body = quadruped.body(1.0)
    targets = body.targets_from_unit(np.random.default_rng(11).random((4, EP.control_steps, body.n_controls)))
    s = DartSimulator()
    try:
        one = forward(s.simulate_batch(body, targets, threads=1))
        two = forward(s.simulate_batch(body, targets, threads=2))
    finally:
        s.close()
    assert np.max(np.abs(one - two)) <= DartSimulator.deterministic


def test_cache_keeps_the_latest_bodies(quadruped):
    from morphdev_plugins.dart.simulator import CACHED_BODIES

    from morphdev_plugins.dart.builder import SETTABLE

    s = DartSimulator()
    body = quadruped.body(0.5)
    bodies = [dataclasses.replace(body, friction=1.0 + i / 10) for i in range(CACHED_BODIES + 2)]
    for b in bodies:
        s.compiled(b)
    assert len(s._cache) == CACHED_BODIES and bodies[-1].structure_key(*SETTABLE) in s._cache
    assert bodies[0].structure_key(*SETTABLE) not in s._cache


@pytest.mark.parametrize("inertia", ["scene", "box"])
def test_link_inertia_is_compiled_as_given(inertia):
    """The scenes' moments (which no solid body has) and solid boxes', about the box centre."""
    body = get_registry().build("morphology", "legged", {"legs": 4, "inertia": inertia}).body(0.5)
    s = DartSimulator()
    want = np.array([link.principal_inertia() for link in body.links])
    assert s.model_inertia(body) == pytest.approx(want, rel=1e-12)
    assert (body.links[1].inertia is not None) == (inertia == "scene")
    for node, link in zip(s.compiled(body).nodes, body.links):
        moment = node.getInertia().getMoment()
        assert np.count_nonzero(moment - np.diag(np.diag(moment))) == 0
        assert np.allclose(node.getInertia().getLocalCOM(), link.center, atol=1e-15)


def _hinge_rig() -> Body:
    # A 1.5 kg arm on a horizontal hinge: gravity (1.5 x 9.81 x 0.1 = 1.5 N m, inside the
    # 2.5 N m cap) lays it on its lower stop when the target is beyond the limit.
    slab = Link("slab", None, (0.0, 0.0, 0.0), (0.4, 0.4, 0.04), (0.0, 0.0, 0.0), 20.0)
    hinge = Joint("hinge", "revolute", (1.0, 0.0, 0.0), -0.5, 0.5, 2.5, max_velocity=2 * math.pi)
    arm = Link("arm", "slab", (0.0, 0.2, 0.3), (0.02, 0.2, 0.02), (0.0, 0.1, 0.0), 1.5, hinge)
    return Body("hinge_rig", (slab, arm), start_height=0.02, extension=0.0, front=(0.2, 0.0, 0.0))


def test_a_joint_laid_on_its_stop_is_driven_off_it():
    """DART lets the stop replace the servo while a joint is past its limit, and a joint that
    came to rest on it ends each step ~1e-12 past it: the V-REP servo path puts it back on
    the limit so the servo can drive it away; servo=pd keeps the earlier behaviour (stuck)."""
    ep = EpisodeConfig(control_steps=20)
    targets = np.r_[np.full((10, 1), -0.6), np.full((10, 1), 0.3)]
    body = _hinge_rig()
    on_stop, released = {}, {}
    for servo in ("vrep", "pd"):
        probe = DartSimulator(DartConfig(servo=servo), ep).probe_joint(body, "hinge", targets)
        on_stop[servo], released[servo] = probe.positions[199], probe.positions[-1]
    assert on_stop["vrep"] == pytest.approx(-0.5, abs=1e-9) and on_stop["pd"] == pytest.approx(-0.5, abs=1e-9)
    assert released["vrep"] == pytest.approx(0.3, abs=1e-4)
    assert released["pd"] == pytest.approx(-0.5, abs=1e-9)
