"""The conformance helpers themselves: skips for backends that cannot run, failures that fail.

The backends here are real registry entries whose factory or method cannot run (no physics
is faked: a check that would need physics from them is the thing that must be skipped).
"""
from __future__ import annotations

import numpy as np
import pytest

from morphdev.episode import EpisodeConfig
from morphdev.plugins import Entry, get_registry
from morphdev.simulator import Simulator
from morphdev.testing import conformance as c
from morphdev.testing.kinematics import joint_positions


class _Unfinished(Simulator):
    """A backend being written: registered, nothing implemented yet."""

    def simulate_batch(self, body, targets, threads=1):
        raise NotImplementedError("being written")

    def trajectory(self, body, targets):
        raise NotImplementedError("being written")


def _no_engine(config, episode):
    import morphdev_no_such_engine  # noqa: F401  (the engine is not installed)


@pytest.fixture
def registry(monkeypatch):
    reg = get_registry()
    for name, factory in (("unfinished", _Unfinished), ("no-engine", _no_engine)):
        monkeypatch.setitem(reg._entries, ("simulator", name), Entry("simulator", name, factory, None, "test", "test"))
    return reg


@pytest.mark.parametrize("check", list(c.CHECKS.values()), ids=list(c.CHECKS))
@pytest.mark.parametrize("name", ["unfinished", "no-engine"])
def test_a_backend_that_cannot_run_is_skipped_with_the_reason(registry, name, check):
    with pytest.raises(c.SkipCheck, match=name):
        check(name)


@pytest.mark.slow
def test_run_all_reports_skips(registry):
    results = c.run_all("unfinished")
    assert set(results) == set(c.CHECKS)
    assert all(isinstance(v, str) and v.startswith("skipped: unfinished") for v in results.values())


def test_a_misbehaving_backend_fails():
    pytest.importorskip("pybullet")
    # A servo 20x too slow must fail the step-response check with its measurement.
    with pytest.raises(c.ConformanceError, match="leg0l_swing reaches 90%"):
        c.check_step_response("pybullet", {"servo_p": 0.005})
    # No friction: the trot cannot walk.
    with pytest.raises(c.ConformanceError, match="forward trot moved"):
        c.check_forward_gait("pybullet", {"ground_friction": 0.0})
    # Growth servos 20x too slow: the legs fall behind a lifetime's ramp.
    with pytest.raises(c.ConformanceError, match="_extend is -[0-9.]+ mm from its ramp's setpoint"):
        c.check_growth_ramp("pybullet", {"servo_p": 0.005})


def test_joint_positions_from_a_trajectory_match_the_engine():
    """Kinematics recovered from link poses equal the joint positions pybullet reports."""
    pytest.importorskip("pybullet")
    _, body = c.legged_body(4, 0.5)
    sim = c.make_simulator("pybullet", None, EpisodeConfig(control_steps=1))
    targets = np.zeros((1, body.n_controls))
    targets[0, 1], targets[0, 2] = 0.6, -0.4
    traj = sim.trajectory(body, targets)
    q = joint_positions(body, traj)
    m = sim._model
    engine = {name: sim._p.getJointState(m.uid, i, physicsClientId=sim._cid)[0] for name, i in m.joint_index.items()}
    for name, value in engine.items():
        assert q[name][-1] == pytest.approx(value, abs=1e-6), name
    sim.close()
