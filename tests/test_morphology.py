"""The paper's three robots against every number of the authors' scenes (docs/paper.md),
and the earlier compact layout against its own numbers.

World positions are computed here from the Body alone (every frame is axis-aligned at zero
joint positions, so a link's world origin is the sum of the origins up its chain), in the
scenes' frame: the body's centre at (body centre x, 0, z_b), z_b = 0.089 m + e.
"""
import math

import numpy as np
import pytest

from morphdev.config import ConfigError
from morphdev.plugins import get_registry

# legs: (body x, body centre x, body mass, pair x front to back, controlled joints)
SCENES = {
    4: (0.30, 0.0, 2.0, [0.145, -0.145], 8),
    6: (0.60, -0.15, 4.0, [0.145, -0.145, -0.445], 12),
    8: (0.90, -0.30, 6.0, [0.145, -0.145, -0.435, -0.725], 16),
}
OPTION = {4: "quadruped", 6: "hexapod", 8: "octopod"}


def robot(legs, **over):
    """The robot as the shipped option morph=<name> (its schema and option file) composes it."""
    from hydra import compose, initialize_config_module

    with initialize_config_module(config_module="morphdev_conf", version_base=None):
        cfg = compose("config", overrides=[f"morph={OPTION[legs]}"] + [f"morph.{k}={v}" for k, v in over.items()])
    return get_registry().build("morphology", "legged", cfg.morph, prefix="morph")


def world(body, stage_extension, name):
    """World origin of link ``name``'s frame in the scene frame (zero joint positions)."""
    legs = len(body.growth_joints)
    cx = SCENES[legs][1]
    link = body.link(name)
    pos = np.array(link.origin, dtype=float)
    while link.parent is not None:
        link = body.link(link.parent)
        pos += np.array(link.origin)
    return pos + [cx, 0.0, 0.089 + stage_extension] - [0, 0, 0]  # the root's origin is (0, 0, 0)


def box_center(body, ext, name):
    return world(body, ext, name) + np.array(body.link(name).center)


@pytest.mark.parametrize("legs", [4, 6, 8])
def test_body_head_masses_and_joint_counts(legs):
    bx, cx, mass, pairs, controls = SCENES[legs]
    m = robot(legs)
    body = m.body(0.0)
    assert body.root.size == pytest.approx((bx, 0.15, 0.01))
    assert body.root.mass == pytest.approx(mass + 0.00314)  # the head rides on the body
    assert body.total_mass == pytest.approx(mass + 0.00314 + legs * 3 * 0.25)
    assert body.n_controls == controls
    # The head (fitness point) at scene x = 0.16 for every robot: front_x0 and the front point.
    assert body.front_x0 == pytest.approx(0.16)
    assert cx + body.front[0] == pytest.approx(0.16) and body.front[1:] == (0.0, 0.0)


@pytest.mark.parametrize("legs", [4, 6, 8])
@pytest.mark.parametrize("stage", [0.0, 0.37, 1.0])
def test_every_leg_joint_anchor_axis_and_segment(legs, stage):
    _, _, _, pairs, _ = SCENES[legs]
    body = robot(legs).body(stage)
    e = 0.075 * stage
    zb = 0.089 + e
    assert body.start_height == pytest.approx(zb)
    assert body.extension == pytest.approx(e)
    for i, px in enumerate(pairs):
        for side, s in (("l", 1.0), ("r", -1.0)):
            leg = f"leg{i}{side}"
            coxa, femur, tibia = (body.link(f"{leg}_{p}") for p in ("coxa", "femur", "tibia"))
            # swing joint at (pair x, -+0.086, z_b - 0.001), axis +z right / -z left
            assert world(body, e, coxa.name) == pytest.approx([px, s * 0.086, zb - 0.001])
            assert coxa.joint.kind == "revolute" and coxa.joint.axis == (0.0, 0.0, -s)
            # coxa: 0.05 along y, centre 0.0365 outward of the swing axis (y = -+0.1225)
            assert coxa.size == pytest.approx((0.02, 0.05, 0.005)) and coxa.mass == 0.25
            assert box_center(body, e, coxa.name) == pytest.approx([px, s * 0.1225, zb - 0.001])
            # lift joint 0.073 outward (y = -+0.159), axis -x on every leg
            assert world(body, e, femur.name) == pytest.approx([px, s * 0.159, zb - 0.001])
            assert femur.joint.axis == (-1.0, 0.0, 0.0)
            # femur: vertical, centre y = -+0.177, spans z_b - 0.0385 .. z_b + 0.0115
            c = box_center(body, e, femur.name)
            assert femur.size == pytest.approx((0.02, 0.005, 0.05)) and femur.mass == 0.25
            assert c == pytest.approx([px, s * 0.177, zb - 0.0135])
            assert (c[2] - 0.025, c[2] + 0.025) == pytest.approx((zb - 0.0385, zb + 0.0115))
            # prismatic joint at the femur's lower end, along -z, 0 .. 0.075 m
            assert world(body, e, tibia.name) == pytest.approx([px, s * 0.177, zb - 0.0385])
            j = tibia.joint
            assert (j.kind, j.axis, j.role, j.lower, j.upper) == ("prismatic", (0.0, 0.0, -1.0), "growth", 0.0, 0.075)
            # tibia in series below the femur, lowered by e: the foot 0.5 mm above the ground
            t = box_center(body, e, tibia.name) - [0, 0, e]
            assert tibia.size == pytest.approx((0.02, 0.005, 0.05)) and tibia.mass == 0.25
            assert t[2] - 0.025 == pytest.approx(0.0005, abs=1e-12)
            assert t[2] - 0.025 == pytest.approx(zb - 0.0885 - e)


@pytest.mark.parametrize("legs", [4, 6, 8])
def test_servo_caps_ranges_and_leg_length(legs):
    m = robot(legs)
    for joint in m.body(0.0).controlled:
        # The scenes' joints span 2 pi (free); the targets stay within +-90 degrees.
        assert (joint.lower, joint.upper) == (pytest.approx(-math.pi), pytest.approx(math.pi))
        assert joint.target_range == (pytest.approx(-math.pi / 2), pytest.approx(math.pi / 2))
        assert joint.max_effort == 2.5 and joint.max_velocity == pytest.approx(6.28319)
    for joint in m.body(0.0).growth_joints:
        assert joint.max_effort == 50.0 and joint.max_velocity == 10.0
    for stage, length in ((0.0, 0.10), (0.5, 0.1375), (1.0, 0.175)):
        assert m.growth_quantity(stage) == pytest.approx(length)
    # The horizontal reach, swing axis to foot, is 0.091 m at every stage.
    body = m.body(1.0)
    assert abs(world(body, 0.075, "leg0r_tibia")[1] - world(body, 0.075, "leg0r_coxa")[1]) == pytest.approx(0.091)


def test_scene_inertia_is_the_scenes_per_unit_mass_values_and_box_is_a_solid_box():
    body = robot(4).body(0.0)
    assert body.link("leg0l_coxa").inertia == pytest.approx(tuple(0.25 * v for v in (0.00113, 0.00347, 0.00547)))
    assert body.link("leg0l_femur").inertia == pytest.approx(tuple(0.25 * v for v in (0.00067, 0.00673, 0.01387)))
    assert body.link("leg0l_tibia").inertia == body.link("leg0l_femur").inertia
    assert body.root.inertia == pytest.approx(tuple((2.0 + 0.00314) * v for v in (0.00025, 0.0005, 0.0075)))
    box = robot(4, inertia="box").body(0.0)
    assert all(link.inertia is None for link in box.links)
    x, y, z = 0.02, 0.05, 0.005
    assert box.link("leg0l_coxa").principal_inertia() == pytest.approx(
        (0.25 / 12 * (y * y + z * z), 0.25 / 12 * (x * x + z * z), 0.25 / 12 * (x * x + y * y)))


def test_compact_layout_is_the_earlier_robot():
    m = robot(4, layout="compact")
    body = m.body(0.0)
    assert body.total_mass == pytest.approx(5.0)
    assert all(sorted(s.size) == sorted((0.05, 0.025, 0.005)) for s in body.links[1:])
    assert all(link.inertia is None for link in body.links)  # inertia=auto: solid boxes
    xs = sorted({link.origin[0] for link in body.links if link.name.endswith("coxa")})
    assert xs == pytest.approx([-0.145, 0.145])
    assert body.link("leg0l_coxa").origin == pytest.approx((0.145, 0.075, 0.0))
    assert body.link("leg0l_femur").joint.axis == (1.0, 0.0, 0.0)  # mirrored lift axes
    assert body.link("leg0r_femur").joint.axis == (-1.0, 0.0, 0.0)
    assert body.start_height == pytest.approx(0.05 + 0.001)
    assert body.front == (0.15, 0.0, 0.0) and body.front_x0 == 0.15
    for joint in body.controlled:  # the joints' range is the targets' span, as before
        assert (joint.lower, joint.upper) == joint.target_range == (pytest.approx(-math.pi / 2), pytest.approx(math.pi / 2))
    assert m.body(1.0).start_height == pytest.approx(0.05 + 0.075 + 0.001)


def test_pair_x_must_match_the_leg_count():
    with pytest.raises(ConfigError, match="pair_x"):
        get_registry().build("morphology", "legged", {"legs": 6, "pair_x": [0.1, 0.0]}, prefix="morph")


def test_targets_map_unit_outputs_onto_plus_minus_90_degrees():
    body = robot(4).body(1.0)
    unit = np.array([[0.0] * 8, [0.5] * 8, [1.0] * 8])
    targets = body.targets_from_unit(unit)
    assert np.allclose(targets[0], -math.pi / 2) and np.allclose(targets[1], 0) and np.allclose(targets[2], math.pi / 2)
