"""The core set's further schedules (step, sigmoid, onset) and what the legged family grows.

Stage values are exact where the schedule's formula is exact; the range-of-motion and torque
options are checked on the body and, end to end, in MuJoCo (a joint commanded to its upper
limit settles at the grown range, not at +-90 degrees).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from morphdev.config import ConfigError
from morphdev.episode import EpisodeConfig
from morphdev.plugins import get_registry


def schedule(name, **cfg):
    return get_registry().build("growth", name, cfg, prefix="growth")


def legged(**cfg):
    return get_registry().build("morphology", "legged", cfg, prefix="morph")


# --- step ---------------------------------------------------------------------------------

@pytest.mark.parametrize("at", [0, 1, 20, 60, 120])
def test_step_is_zero_before_at_and_one_from_at(at):
    s = schedule("step", at=at)
    assert [s.stage(g) for g in range(200)] == [0.0] * at + [1.0] * (200 - at)
    assert s.ends_at() == at


def test_step_refuses_negative_at():
    with pytest.raises(ConfigError, match=r"growth.at=-1: must be >= 0"):
        schedule("step", at=-1)


# --- onset --------------------------------------------------------------------------------

def test_onset_is_linear_between_start_and_until():
    s = schedule("onset", start=20, until=80)
    assert all(s.stage(g) == 0.0 for g in range(21))
    assert s.stage(50) == 0.5 and s.stage(35) == 0.25 and s.stage(80) == 1.0
    assert all(s.stage(g) == 1.0 for g in range(80, 300))
    assert s.ends_at() == 80


def test_onset_from_zero_is_the_papers_linear_schedule():
    onset, linear = schedule("onset", start=0, until=60), schedule("linear", until=60)
    assert [onset.stage(g) for g in range(300)] == [linear.stage(g) for g in range(300)]


@pytest.mark.parametrize("start,until", [(80, 80), (90, 80)])
def test_onset_needs_start_before_until(start, until):
    with pytest.raises(ConfigError, match=rf"growth.start={start}: must be < growth.until={until}"):
        schedule("onset", start=start, until=until)


# --- sigmoid ------------------------------------------------------------------------------

@pytest.mark.parametrize("center,width", [(60, 10), (20, 2), (100, 40), (5, 50)])
def test_sigmoid_is_zero_at_start_half_at_center_one_from_twice_center(center, width):
    s = schedule("sigmoid", center=center, width=width)
    stages = np.array([s.stage(g) for g in range(300)])
    assert stages[0] == 0.0
    assert s.stage(center) == pytest.approx(0.5, abs=1e-12)
    assert np.all(stages[2 * center:] == 1.0) and s.ends_at() == 2 * center
    assert np.all(np.diff(stages) >= 0)  # monotone
    assert np.all(np.diff(stages[: 2 * center + 1]) > 0)  # strictly rising inside the window
    # Symmetric about the centre: stage(c + d) = 1 - stage(c - d).
    for d in range(1, center):
        assert s.stage(center + d) == pytest.approx(1 - s.stage(center - d), abs=1e-12)


def test_sigmoid_follows_the_logistic_curve():
    c, w = 60.0, 10.0
    s = schedule("sigmoid", center=c, width=w)
    sig = lambda x: 1 / (1 + math.exp(-x))  # noqa: E731
    lo, hi = sig(-c / w), sig(c / w)
    for g in (1, 30, 55, 70, 119):
        assert s.stage(g) == pytest.approx((sig((g - c) / w) - lo) / (hi - lo), rel=1e-12)
    # Narrow width approaches a step at the centre.
    narrow = schedule("sigmoid", center=60, width=0.5)
    assert narrow.stage(55) < 1e-4 and narrow.stage(65) > 1 - 1e-4


def test_sigmoid_center_zero_is_the_reference_and_width_must_be_positive():
    assert [schedule("sigmoid", center=0, width=5).stage(g) for g in range(5)] == [1.0] * 5
    with pytest.raises(ConfigError, match=r"growth.width=0.0: must be > 0"):
        schedule("sigmoid", center=60, width=0.0)


@pytest.mark.slow
def test_shipped_yaml_options_are_valid():
    """The shipped options growth=step, sigmoid and onset compose into valid schedules."""
    from tests.conftest import shipped_option

    for option in ("step", "sigmoid", "onset"):
        data = shipped_option("growth", option)
        assert data["name"] == option
        s = get_registry().build("growth", data.pop("name"), data, prefix="growth")
        assert s.stage(0) == 0.0 and s.stage(s.ends_at()) == 1.0


# --- what grows: the legged family's `grows` option ----------------------------------------

def test_default_grows_leg_length_and_keeps_full_range_and_torque():
    m = legged()
    for stage in (0.0, 0.5, 1.0):
        body = m.body(stage)
        assert body.extension == pytest.approx(0.075 * stage)
        assert all((*j.target_range, j.max_effort) == (-math.pi / 2, math.pi / 2, 2.5) for j in body.controlled)


@pytest.mark.parametrize("stage,deg", [(0.0, 22.5), (0.5, 56.25), (1.0, 90.0), (-1.0, 22.5), (2.0, 90.0)])
def test_range_of_motion_grows_from_a_fraction_to_90_degrees(stage, deg):
    m = legged(grows="range_of_motion", range_start_fraction=0.25)
    body = m.body(stage)
    for j in body.controlled:
        assert (j.lower, j.upper) == (pytest.approx(-math.radians(deg)), pytest.approx(math.radians(deg)))
        assert j.max_effort == 2.5
    # Legs stay full length; the growth joints keep their stroke.
    assert body.extension == 0.075 and m.growth_quantity(stage) == pytest.approx(0.175)
    assert body.start_height == pytest.approx(0.089 + 0.075)  # the scenes: z_b = 0.089 m + e
    assert all((j.lower, j.upper) == (0.0, 0.075) for j in body.growth_joints)
    # Controller outputs map onto the grown range: o = 1 is the current upper limit.
    assert np.allclose(body.targets_from_unit(np.ones(body.n_controls)), math.radians(deg))


@pytest.mark.parametrize("stage,cap", [(0.0, 1.0), (0.5, 1.75), (1.0, 2.5)])
def test_torque_grows_from_a_fraction_to_the_papers_cap(stage, cap):
    body = legged(grows="torque", torque_start_fraction=0.4).body(stage)
    assert all(j.max_effort == pytest.approx(cap) for j in body.controlled)
    assert all(j.target_range == (-math.pi / 2, math.pi / 2) for j in body.controlled)
    assert body.extension == 0.075


def test_bad_grows_and_fraction_are_refused():
    with pytest.raises(ConfigError, match=r"morph.grows=mass: not allowed; choose one of: leg_length, range_of_motion, torque"):
        legged(grows="mass")
    with pytest.raises(ConfigError, match=r"morph.range_start_fraction=0.0: must be > 0.0 and <= 1.0"):
        legged(grows="range_of_motion", range_start_fraction=0.0)


def test_mujoco_joint_settles_at_the_grown_range():
    """End to end in a real engine: the limit the body declares is the one the servo reaches."""
    pytest.importorskip("mujoco")
    ep = EpisodeConfig(control_steps=10)
    sim = get_registry().build("simulator", "mujoco", {}, prefix="sim", episode=ep)
    reached = {}
    for stage in (0.0, 1.0):
        body = legged(grows="range_of_motion", range_start_fraction=0.25).body(stage)
        targets = body.targets_from_unit(np.full((ep.control_steps, body.n_controls), 1.0))
        try:
            probe = sim.probe_joint(body, "leg0l_swing", targets)
        except NotImplementedError:
            pytest.skip("mujoco backend has no probe_joint")
        reached[stage] = float(probe.positions[-1])
    sim.close()
    # A free swing joint (vertical axis) reaches its commanded limit; 22.5 deg vs 90 deg.
    assert reached[0.0] == pytest.approx(math.radians(22.5), abs=math.radians(3))
    assert reached[1.0] == pytest.approx(math.radians(90.0), abs=math.radians(6))
