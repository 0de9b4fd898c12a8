"""pybullet backend specifics beyond the shared conformance suite (real pybullet, small sizes)."""
from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET

import numpy as np
import pytest

pytest.importorskip("pybullet")

from morphdev.config import ConfigError  # noqa: E402
from morphdev.episode import EpisodeConfig  # noqa: E402
from morphdev.plugins import get_registry  # noqa: E402
from morphdev.testing.gaits import trot  # noqa: E402
from morphdev.testing.kinematics import joint_positions  # noqa: E402
from tests.conftest import shipped_option  # noqa: E402

SHORT = EpisodeConfig(control_steps=8)


def _sim(episode: EpisodeConfig = SHORT, **config):
    return get_registry().build("simulator", "pybullet", config, prefix="sim", episode=episode)


def _body(legs: int = 4, stage: float = 0.5):
    return get_registry().build("morphology", "legged", {"legs": legs}).body(stage)


def _targets(body, n: int, seed: int = 0) -> np.ndarray:
    lo, hi = body.control_ranges()
    return np.random.default_rng(seed).uniform(lo, hi, (n, SHORT.control_steps, body.n_controls))


def test_config_file_matches_the_schema_and_builds():
    section = shipped_option("sim", "pybullet")
    assert section["name"] == "pybullet"
    from morphdev_plugins.pybullet import PybulletConfig

    fields = {f.name for f in dataclasses.fields(PybulletConfig)}
    assert set(section) - {"name"} == fields  # every key documented in the YAML, none unknown
    sim = get_registry().build("simulator", "pybullet", section, prefix="sim", episode=SHORT)
    assert sim._kp_rev == pytest.approx(0.1)  # 5 ms / 50 ms
    sim.close()
    with pytest.raises(ConfigError, match="sim.revolute_time_constant"):
        _sim(revolute_time_constant=0.0)
    assert sim.config.servo == "vrep" and sim.config.servo_p == 0.1
    with pytest.raises(ConfigError, match="sim.servo=velocity: not allowed; choose one of: vrep, pd"):
        _sim(servo="velocity")
    with pytest.raises(ConfigError, match="sim.servo_p"):
        _sim(servo_p=0.0)


def test_engine_version():
    from morphdev_plugins.pybullet import PybulletSimulator

    assert PybulletSimulator.engine_version() == "pybullet 3.2.7"


def test_urdf_describes_every_link_and_joint():
    body = _body(6)
    root = ET.fromstring(_sim().urdf(body))
    assert [l.get("name") for l in root.iter("link")] == [l.name for l in body.links]
    joints = {j.get("name"): j for j in root.iter("joint")}
    for link, joint in body.joints:
        el = joints[joint.name]
        assert el.get("type") == joint.kind
        assert float(el.find("limit").get("effort")) == joint.max_effort
        assert float(el.find("limit").get("velocity")) == joint.max_velocity
        assert el.find("child").get("link") == link.name


def test_independent_clients_in_one_process():
    """Two simulators interleaved give the bits each gives alone (separate DIRECT clients)."""
    body, other = _body(4, 0.0), _body(8, 1.0)
    a, b = _sim(), _sim()
    ta, tb = _targets(body, 2, seed=1), _targets(other, 2, seed=2)
    alone = _sim().simulate_batch(body, ta).front_end
    ra1 = a.simulate_batch(body, ta[:1])
    b.simulate_batch(other, tb[:1])
    ra2 = a.simulate_batch(body, ta[1:])
    assert np.array_equal(np.concatenate([ra1.front_end, ra2.front_end]), alone)
    assert a._cid != b._cid


def test_reset_by_restore_equals_a_fresh_load():
    sim, body = _sim(), _body()
    t = _targets(body, 1, seed=4)
    first = sim.simulate_batch(body, t).front_end
    sim._drop()  # forces a reload from the URDF
    assert np.array_equal(sim.simulate_batch(body, t).front_end, first)


def test_an_episode_does_not_inherit_the_last_ones_contacts():
    """A robot standing still ends where the next episode starts; the saved start state
    holds the start pose's contacts, so the next episode gets the bits of a fresh load
    (restoreState alone kept the old contact points, ~1e-6 m after a second)."""
    ep = EpisodeConfig(control_steps=6)
    body = _body(4, 0.6)
    stand, lean = np.zeros((1, 6, body.n_controls)), np.full((1, 6, body.n_controls), 0.05)
    fresh = _sim(ep).simulate_batch(body, stand).front_end
    sim = _sim(ep)
    sim.simulate_batch(body, lean)
    assert np.array_equal(sim.simulate_batch(body, stand).front_end, fresh)
    assert np.array_equal(sim.simulate_batch(body, stand).front_end, fresh)


def test_limits_set_in_place_stop_the_joints_as_loaded_ones_do():
    """grows=range_of_motion: the model loaded at stage 1 (+-90 deg) is given stage 0's
    +-22.5 deg limits by changeDynamics; targets far beyond them press on the new stops."""
    morph = get_registry().build("morphology", "legged", {"legs": 4, "grows": "range_of_motion"})
    small, large = morph.body(0.0), morph.body(1.0)
    targets = np.full((1, SHORT.control_steps, small.n_controls), 3.0)
    sim = _sim()
    sim.simulate_batch(large, targets)
    traj = sim.trajectory(small, targets[0])
    assert sim.compiles == 1
    fresh = _sim().trajectory(small, targets[0])
    assert np.array_equal(traj.positions, fresh.positions)
    q = joint_positions(small, traj)
    limit = small.controlled[0].upper
    assert limit == pytest.approx(np.pi / 8)
    assert max(np.max(np.abs(q[j.name])) for j in small.controlled) == pytest.approx(limit, abs=0.02)


def test_trajectory_matches_the_batch_and_starts_at_the_start_pose():
    sim, body = _sim(), _body(4, 1.0)
    t = trot(body, SHORT.control_steps)
    traj = sim.trajectory(body, t)
    res = sim.simulate_batch(body, t[None])
    assert traj.positions.shape == (SHORT.control_steps + 1, len(body.links), 3)
    assert np.allclose(np.linalg.norm(traj.quaternions, axis=-1), 1.0)
    assert np.allclose(traj.quaternions[0], [1, 0, 0, 0])
    assert traj.positions[0, 0, 2] == pytest.approx(body.start_height)
    assert np.array_equal(traj.front[-1], res.front_end[0])
    assert np.allclose(traj.front[0], [body.front[0], body.front[1], body.start_height + body.front[2]])


def test_front_point_with_an_offset_root_box():
    """pybullet reports the root's inertial frame; the front must still be in the link frame."""
    body = _body(4, 0.0)
    root = dataclasses.replace(body.root, center=(0.03, 0.0, 0.0))
    shifted = dataclasses.replace(body, links=(root, *body.links[1:]))
    traj = _sim(EpisodeConfig(control_steps=1)).trajectory(shifted, np.zeros((1, shifted.n_controls)))
    assert np.allclose(traj.front[0], [body.front[0], 0.0, shifted.start_height], atol=1e-9)
    assert traj.positions[0, 0, 0] == pytest.approx(0.03)


def test_a_blow_up_is_flagged_and_the_model_reloaded():
    sim, body = _sim(), _body()
    t = _targets(body, 2, seed=5)
    t[0, 3, 0] = np.inf
    res = sim.simulate_batch(body, t)
    assert res.unstable.tolist() == [True, False]
    assert np.all(np.isnan(res.front_end[0])) and np.all(np.isfinite(res.front_end[1]))
    assert np.array_equal(sim.simulate_batch(body, t[1:]).front_end, res.front_end[1:])


def test_probe_reports_capped_efforts_per_physics_step():
    sim, body = _sim(EpisodeConfig(control_steps=3)), _body()
    targets = np.zeros((3, body.n_controls))
    targets[:, 0] = np.pi / 4
    probe = sim.probe_joint(body, body.controlled[0].name, targets)
    assert probe.times.shape == probe.positions.shape == probe.efforts.shape == (60,)
    assert probe.times[0] == pytest.approx(0.005)
    assert np.max(np.abs(probe.efforts)) == pytest.approx(2.5)  # the cap binds at the step
    assert probe.positions[-1] == pytest.approx(np.pi / 4, abs=1e-2)  # foot friction on the ground


def _without_velocity_caps(body):
    links = [body.links[0]] + [
        dataclasses.replace(l, joint=dataclasses.replace(l.joint, max_velocity=float("inf"))) for l in body.links[1:]
    ]
    return dataclasses.replace(body, links=tuple(links))


def test_pd_servo_ignores_the_velocity_cap_and_vrep_applies_it():
    """servo=pd is the earlier servo bit for bit, whatever Joint.max_velocity says (the URDF's
    velocity limit does not reach pybullet's motors); servo=vrep caps the velocity."""
    body = _body(4, 1.0)
    assert {j.max_velocity for j in body.controlled} == {6.28319}
    uncapped = _without_velocity_caps(body)
    t = _targets(body, 2, seed=6)
    pd = _sim(servo="pd")
    assert np.array_equal(pd.simulate_batch(body, t).front_end, pd.simulate_batch(uncapped, t).front_end)
    vrep = _sim()
    assert not np.array_equal(vrep.simulate_batch(body, t).front_end, vrep.simulate_batch(uncapped, t).front_end)


def test_explicit_inertia_is_loaded_as_given(capfd):
    """The scenes' moments break the triangle inequality, which pybullet's URDF importer
    answers by zeroing the inertia; the backend sets them after loading instead."""
    from morphdev_plugins.pybullet.urdf import body_to_urdf, bullet_accepts

    sim = _sim()
    for inertia in ("scene", "box"):
        body = get_registry().build("morphology", "legged", {"legs": 4, "inertia": inertia}).body(0.5)
        want = np.array([l.principal_inertia() for l in body.links])
        got = sim.model_inertia(body)
        assert got == pytest.approx(want, rel=1e-12)
        refused = [not bullet_accepts(m) for m in want]
        assert any(refused) == (inertia == "scene")
        # The URDF for other tools carries the real moments; the file loaded, placeholders.
        shown = ET.fromstring(sim.urdf(body))
        loaded = ET.fromstring(body_to_urdf(body, loadable=True))
        for link, moments, bad in zip(body.links, want, refused):
            ixx = [float(el.find("inertial/inertia").get("ixx")) for el in (shown, loaded)
                   for el in el.iter("link") if el.get("name") == link.name]
            assert ixx[0] == moments[0]
            assert ixx[1] == (link.box_inertia()[0] if bad else moments[0])
    assert "Bad inertia" not in capfd.readouterr().out
