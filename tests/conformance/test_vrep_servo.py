"""The V-REP servo checks beyond the shared suite, on the real engines.

The suite (test_conformance.py) runs ``check_servo_step_*`` and ``check_servo_sag`` on every
registered backend whose config has ``servo="vrep"`` (MuJoCo's included, from the moment its
config has that key). Here: pybullet and DART hold the law far tighter than the suite's
tolerances (both solve it as a velocity constraint), and the checks fail on servos that
break it.
"""
from __future__ import annotations

import math

import pytest

from morphdev.testing import conformance as c

P, DT = 0.1, 0.005
# The law applied per physics step shrinks the error by 1 - P each step.
DISCRETE_RATE = -math.log(1.0 - P) / DT  # 21.07 /s


def _engine(name: str) -> None:
    pytest.importorskip({"pybullet": "pybullet", "dart": "dartpy", "mujoco": "mujoco"}[name])


@pytest.mark.parametrize("kind", ["revolute", "prismatic"])
@pytest.mark.parametrize("engine", ["pybullet", "dart"])
def test_velocity_constraint_engines_follow_the_law(engine, kind):
    _engine(engine)
    r = c.check_servo_step(engine, None, kind)
    vmax = 2 * math.pi if kind == "revolute" else 10.0
    assert r["slew_deviation"] < 1e-4  # slewing at v_max to 0.01 %
    assert r["peak_velocity"] <= vmax * (1 + 1e-5)
    assert r["rate"] == pytest.approx(DISCRETE_RATE, rel=0.005)
    assert r["fit_residual"] < 0.02


@pytest.mark.parametrize("engine", ["pybullet", "dart"])
def test_the_earlier_servo_breaks_the_velocity_cap(engine):
    """servo=pd has no velocity cap: a 1.5 rad step starts at 20 x 1.5 = 30 rad/s."""
    _engine(engine)
    with pytest.raises(c.ConformanceError, match="slews at .*v_max 6.283"):
        c.check_servo_step(engine, {"servo": "pd"}, "revolute", any_servo=True)


def test_a_backend_without_the_vrep_servo_is_skipped():
    _engine("pybullet")
    with pytest.raises(c.SkipCheck, match="servo='pd'"):
        c.check_servo_step("pybullet", {"servo": "pd"})
    with pytest.raises(c.SkipCheck, match="servo='pd'"):
        c.check_servo_sag("pybullet", {"servo": "pd"})


def test_a_weak_servo_fails_the_sag_check():
    # P = 0.001 corrects 0.2 /s: pybullet's iterative solver lets the legs creep by ~2 mm.
    _engine("pybullet")
    with pytest.raises(c.ConformanceError, match="sags to|leaves the extension"):
        c.check_servo_sag("pybullet", {"servo_p": 0.001}, legs=(4,))


def test_mujoco_pd_servo_sags():
    """The position servo (kp 5, kv 0.2) the V-REP servo replaces creeps past 3 mrad."""
    _engine("mujoco")
    from morphdev_plugins.mujoco.config import MujocoConfig

    if not hasattr(MujocoConfig, "servo"):
        pytest.skip("MujocoConfig has no servo setting yet")
    with pytest.raises(c.ConformanceError, match="sags to"):
        c.check_servo_sag("mujoco", {"servo": "pd"}, legs=(4,), any_servo=True)
