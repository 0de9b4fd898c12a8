"""The ODE backend on the real engine (the system's libode 0.16, ctypes), small sizes.

The shared conformance suite runs it too (tests/conformance/test_conformance.py); this file
holds what is ODE's own: the binding, the model as V-REP builds it, the runs through the
generation loop, and the message without the library.
"""
from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from morphdev.body import Body, Joint, Link
from morphdev.config import ConfigError
from morphdev.episode import EpisodeConfig, fitness_from
from morphdev.plugins import get_registry
from morphdev.simulator import GrowthPlan
from morphdev.testing import conformance
from morphdev.testing.gaits import trot
from morphdev.testing.kinematics import joint_positions
from tests.conftest import run_cli, run_history, shipped_option

binding = pytest.importorskip("morphdev_plugins.ode.binding")
try:
    binding.load()
except binding.OdeMissing as err:  # the library is not installed: everything here needs it
    pytest.skip(str(err), allow_module_level=True)

from morphdev_plugins.ode import OdeConfig, ode_simulator  # noqa: E402
from morphdev_plugins.ode.simulator import OdeSimulator  # noqa: E402

EP = EpisodeConfig()
SHORT = EpisodeConfig(control_steps=8)


def _sim(episode: EpisodeConfig = SHORT, **config) -> OdeSimulator:
    return get_registry().build("simulator", "ode", config, prefix="sim", episode=episode)


def _morph(legs: int = 4, **config):
    return get_registry().build("morphology", "legged", {"legs": legs, **config})


def _fitness(sim, raw) -> np.ndarray:
    return fitness_from(raw.front_start, raw.front_end, raw.unstable, sim.episode)[0]


# -- the plugin, its config and the binding --------------------------------------------------------
def test_registered_factory_and_shipped_config():
    entry = get_registry().entry("simulator", "ode")
    assert entry.factory is ode_simulator
    assert ode_simulator.native_batch is False and ode_simulator.lifetime_growth is True
    section = shipped_option("sim", "ode")
    assert section["name"] == "ode"
    assert set(section) - {"name"} == {f.name for f in dataclasses.fields(OdeConfig)}
    sim = get_registry().build("simulator", "ode", section, prefix="sim", episode=SHORT)
    c = sim.config
    # V-REP's ODE: the defaults, number for number
    assert (c.erp, c.cfm, c.solver, c.iterations, c.gravity) == (0.6, 1e-5, "quickstep", 100, 9.81)
    assert (c.contact_surface_layer, c.contact_erp, c.contact_cfm, c.contact_approx1, c.max_contacts) == (
        0.0002, 0.2, 0.0, True, 4)
    assert (c.servo, c.servo_p, c.joint_limits, c.max_angular_speed) == ("vrep", 0.1, False, 0.0)
    assert sim.lifetime_growth and sim.deterministic == "bitwise"
    with pytest.raises(ConfigError, match="sim.iterations"):
        _sim(iterations=0)
    with pytest.raises(ConfigError, match="sim.solver=dantzig: not allowed; choose one of: quickstep, step"):
        _sim(solver="dantzig")


def test_engine_version_and_double_precision():
    assert OdeSimulator.engine_version() == "ode 0.16.2"
    lib = binding.load()
    assert lib.dCheckConfiguration(b"ODE_double_precision") == 1


def test_importing_the_plugin_loads_no_ode_and_a_missing_library_is_one_line(tmp_path):
    code = ("import sys; import morphdev_plugins.ode as p; from morphdev.plugins import get_registry; "
            "get_registry(); import morphdev_plugins.ode.binding as b; print(b._lib is None); "
            "from morphdev.testing import conformance as c\n"
            "try:\n    c.make_simulator('ode')\nexcept c.SkipCheck as e:\n    print('skip', e)")
    env = {**os.environ, "MORPHDEV_LIBODE": str(tmp_path / "no-libode.so")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == "True"  # registering the plugin loaded no library
    assert lines[1].startswith("skip ode: engine not importable") and "apt-get install libode-dev" in lines[1]


@pytest.mark.slow  # a CLI process
def test_the_command_line_says_what_to_install_without_the_library(tmp_path):
    env = {"MORPHDEV_LIBODE": str(tmp_path / "no-libode.so")}
    common = ["sim=ode", "generations=1", "learner.population=2", "record=false", "progress=false"]
    r = run_cli(*common, "evaluator=serial", cwd=tmp_path, env=env)
    assert r.returncode == 2, r.stderr[-2000:]
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("morphdev: error: ") and "apt-get install libode-dev" in err[0]
    # The pool's workers build the simulator: the pool's error holds the worker's, whose last
    # line is the same.
    r = run_cli(*common, "evaluator=pool", "evaluator.workers=1", cwd=tmp_path, env=env)
    assert r.returncode != 0 and "OdeMissing: sim=ode needs the ODE library" in r.stderr


# -- the model ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("legs", [4, 8])
def test_mass_and_inertia_as_compiled_are_the_bodys(legs):
    sim = _sim()
    for inertia in ("scene", "box"):
        body = _morph(legs, inertia=inertia).body(0.5)
        assert sim.model_mass(body) == pytest.approx(body.total_mass, rel=1e-12)
        want = np.array([link.principal_inertia() for link in body.links])
        assert np.allclose(sim.model_inertia(body), want, rtol=1e-12, atol=0)


def test_start_pose_follows_the_body_conventions():
    body = _morph(4).body(1.0)
    traj = _sim(EpisodeConfig(control_steps=1)).trajectory(body, np.zeros((1, body.n_controls)))
    # t = 0: every link at its box centre, frames unrotated, root at x = y = 0, z = start_height
    origin = {body.root.name: np.array([0.0, 0.0, body.start_height])}
    for i, link in enumerate(body.links):
        if link.parent is not None:
            o = origin[link.parent] + np.asarray(link.origin)
            if link.joint.kind == "prismatic":
                o = o + np.asarray(link.joint.axis) * body.setpoint(link.joint)
            origin[link.name] = o
        assert np.allclose(traj.positions[0, i], origin[link.name] + np.asarray(link.center), atol=1e-12)
    assert np.allclose(traj.quaternions[0], [1.0, 0.0, 0.0, 0.0])
    assert np.allclose(traj.front[0], [body.front[0], 0.0, body.start_height])
    q = joint_positions(body, traj)
    assert all(abs(q[j.name][0] - body.extension) < 1e-12 for j in body.growth_joints)


@pytest.mark.parametrize("stage", [0.0, 1.0])
def test_stands_for_a_second_at_zero_targets(stage):
    morph = _morph(4)
    body = morph.body(stage)
    ep = EpisodeConfig(control_steps=10)
    traj = _sim(ep).trajectory(body, np.zeros((10, body.n_controls)))
    z = traj.positions[:, 0, 2]
    # It settles 0.2 mm into the floor: the contact surface layer that ODE leaves uncorrected.
    assert abs(z[-1] - (morph.standing_height(stage) - 0.0002)) < 1e-4
    assert np.ptp(z[5:]) < 1e-4  # and holds that height
    assert np.max(np.abs(traj.positions[-1, 0, :2])) < 1e-3  # without drifting
    q = joint_positions(body, traj)
    assert max(float(np.max(np.abs(q[j.name]))) for j in body.controlled) < 1e-3
    assert max(float(np.max(np.abs(q[j.name] - body.extension))) for j in body.growth_joints) < 1e-4


def test_joint_positions_are_the_childs_about_the_joints_own_axis():
    """A positive target turns a joint positively about its axis (the right-hand rule), as
    the trajectory's link poses show: ODE's own reading and the kinematics agree."""
    body = _morph(4).body(0.0)
    ep = EpisodeConfig(control_steps=3)
    targets = np.zeros((3, body.n_controls))
    targets[:, 0] = 0.3  # leg0l_swing
    sim = _sim(ep)
    q = joint_positions(body, sim.trajectory(body, targets))
    probe = sim.probe_joint(body, body.controlled[0].name, targets)
    assert q[body.controlled[0].name][-1] == pytest.approx(probe.positions[-1], abs=1e-6)
    assert probe.positions[-1] == pytest.approx(0.3, abs=0.02)


def _limited_rig(limit: float) -> Body:
    slab = Link("slab", None, (0.0, 0.0, 0.0), (0.4, 0.4, 0.04), (0.0, 0.0, 0.0), 20.0)
    joint = Joint("servo", "revolute", (0.0, 0.0, 1.0), -limit, limit, 2.5, max_velocity=2 * math.pi,
                  target_lower=-1.5, target_upper=1.5)
    arm = Link("arm", "slab", (0.0, 0.2, 0.0), (0.02, 0.05, 0.005), (0.0, 0.0365, 0.0), 0.25, joint)
    return Body("limited", (slab, arm), start_height=0.02, extension=0.0, front=(0.2, 0.0, 0.0))


def test_joint_limits_are_off_by_default_and_the_bodys_ranges_when_on():
    body = _limited_rig(0.5)
    ep = EpisodeConfig(control_steps=10)
    targets = np.full((10, 1), 1.2)
    free = _sim(ep).probe_joint(body, "servo", targets).positions
    stopped = _sim(ep, joint_limits=True).probe_joint(body, "servo", targets).positions
    assert free[-1] == pytest.approx(1.2, abs=1e-3)  # the scenes' joints: no stops
    # ... the stop: one step's overshoot at 2 pi rad/s (31 mrad) at the impact, then held
    assert stopped.max() < 0.5 + 0.035 and stopped[-1] == pytest.approx(0.5, abs=1e-3)


def test_targets_are_clipped_to_the_target_range():
    body = _limited_rig(math.pi)
    ep = EpisodeConfig(control_steps=10)
    q = _sim(ep).probe_joint(body, "servo", np.full((10, 1), 3.0)).positions
    assert q[-1] == pytest.approx(1.5, abs=1e-3)


def test_the_prismatic_servo_law_is_exact_with_the_exact_solver():
    """The suite's prismatic step (an expected failure at V-REP's QuickStep settings, see
    KNOWN_FAILURES in tests/conformance/test_conformance.py) passes with dWorldStep: the law
    is right, QuickStep's 100 iterations do not hold the rig."""
    out = conformance.check_servo_step("ode", {"solver": "step"}, "prismatic")
    assert out["rate"] == pytest.approx(-math.log(0.9) / 0.005, rel=1e-3)
    assert out["slew_deviation"] < 1e-6 and out["peak_effort"] <= 50.0 * (1 + 1e-9)


# -- episodes ----------------------------------------------------------------------------------------
def test_repeatable_bitwise_and_blowups_flagged():
    body = _morph(4).body(0.5)
    lo, hi = body.control_ranges()
    targets = np.random.default_rng(5).uniform(lo, hi, (3, SHORT.control_steps, body.n_controls))
    a, b = _sim(), _sim()
    first = a.simulate_batch(body, targets)
    a.simulate_batch(_morph(8).body(1.0), np.zeros((1, SHORT.control_steps, 16)))
    again = a.simulate_batch(body, targets[::-1])
    fresh = b.simulate_batch(body, targets[1:2])
    assert np.array_equal(first.front_end, again.front_end[::-1])
    assert np.array_equal(first.front_end[1:2], fresh.front_end)
    poison = targets[:1].copy()
    poison[0, 3, 2] = np.inf
    raw = a.simulate_batch(body, poison)
    assert raw.unstable.tolist() == [True] and np.all(np.isnan(raw.front_end))
    assert np.array_equal(a.simulate_batch(body, targets[:1]).front_end, first.front_end[:1])


def test_a_growth_plan_starts_each_episode_where_it_says():
    morph = _morph(4)
    body = morph.body(0.5)
    ep = EpisodeConfig(control_steps=4)
    g = len(body.growth_joints)
    plan = GrowthPlan(np.full((1, g), 0.01), np.full((1, 4, g), 0.06), np.array([morph.standing_height(0.0) + 0.0105]))
    traj = _sim(ep).trajectory(body, np.zeros((4, body.n_controls)), growth=plan)
    q = joint_positions(body, traj)
    assert traj.positions[0, 0, 2] == pytest.approx(plan.start_height[0], abs=1e-12)
    assert all(q[j.name][0] == pytest.approx(0.01, abs=1e-12) for j in body.growth_joints)
    assert all(abs(q[j.name][-1] - 0.06) < 0.003 for j in body.growth_joints)
    with pytest.raises(ValueError, match="growth setpoints must be"):
        _sim(ep).simulate_batch(body, np.zeros((2, 4, body.n_controls)), growth=plan)


def test_closed_loop_observes_the_controlled_joints_and_matches_the_batch():
    body = _morph(4).body(0.0)
    targets = trot(body, SHORT.control_steps)
    sim = _sim()
    seen = []

    def policy(k, obs):
        seen.append(np.array(obs))
        return targets[k]

    closed = sim.simulate_policy(body, policy)
    opened = sim.simulate_batch(body, targets[None])
    assert np.array_equal(closed.front_end, opened.front_end)
    assert len(seen) == SHORT.control_steps and seen[0].shape == (body.n_controls,)
    assert np.allclose(seen[0], 0.0, atol=1e-9)


def test_a_body_ode_would_abort_on_is_refused():
    body = _limited_rig(math.pi)
    bad = dataclasses.replace(body, links=(body.links[0], dataclasses.replace(body.links[1], inertia=(0.0, 1e-4, 1e-4))))
    with pytest.raises(ValueError, match="positive mass and positive moments"):
        _sim().simulate_batch(bad, np.zeros((1, SHORT.control_steps, 1)))


# -- through the generation loop ---------------------------------------------------------------------
@pytest.mark.slow  # a CLI process, 12 octopod episodes
def test_the_issues_command_runs(tmp_path):
    r = run_cli("sim=ode", "morph=octopod", "growth.until=100", "generations=2", "learner.population=6",
                "record=false", "progress=false", "hydra.run.dir=run", cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    rows = (tmp_path / "run" / "history.csv").read_text().splitlines()
    assert len(rows) == 3  # header and two generations
    summary = (tmp_path / "run" / "summary.json").read_text()
    assert '"ode": "0.16.2"' in summary


@pytest.mark.slow  # two short runs, one with two worker processes
def test_pool_gives_the_serial_history(tmp_path):
    common = ["sim=ode", "generations=2", "learner.population=6"]
    serial = run_history([*common, "evaluator=serial"], tmp_path / "serial")
    pool = run_history([*common, "evaluator=pool", "evaluator.workers=2"], tmp_path / "pool")
    assert len(serial) == 2 and serial == pool
    assert all(int(r["unstable"]) == 0 for r in serial)


@pytest.mark.slow  # two short runs
def test_a_lifetime_development_runs(tmp_path):
    """development=lifetime (legs 0.10 -> 0.175 m within every episode): the plan reaches the
    engine, the legs grow, and the history is not the fixed body's."""
    common = ["sim=ode", "growth=constant", "generations=2", "learner.population=6", "evaluator=serial"]
    lifetime = run_history([*common, "development=lifetime"], tmp_path / "lifetime")
    fixed = run_history(common, tmp_path / "fixed")
    assert len(lifetime) == 2
    assert [float(r["dev_end_leg_length_m_median"]) for r in lifetime] == pytest.approx([0.175, 0.175])
    assert all(int(r["unstable"]) == 0 for r in lifetime)
    assert [r["median"] for r in lifetime] != [r["median"] for r in fixed]
