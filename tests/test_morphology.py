"""The paper's three robots: masses, dimensions, leg lengths, joints."""
import math

import numpy as np
import pytest

from morphdev.registry import get_registry

PAPER = {  # legs: (body x length, controlled joints)
    4: (0.30, 8),
    6: (0.60, 12),
    8: (0.90, 16),
}


def robot(legs):
    return get_registry().build("morphology", "legged", {"legs": legs, "body_size": [PAPER[legs][0], 0.15, 0.01]})


def leg_tip_offset(body, leg):
    """Chain length hip -> foot tip: sum of the joint-to-joint offsets plus the last segment."""
    coxa, femur, tibia = (body.link(f"{leg}_{p}") for p in ("coxa", "femur", "tibia"))
    chain = np.linalg.norm(femur.origin) + np.linalg.norm(tibia.origin) + body.extension
    return chain + tibia.size[2]


@pytest.mark.parametrize("legs", [4, 6, 8])
def test_masses_dimensions_and_joints(legs):
    body = robot(legs).body(0.0)
    assert body.total_mass == pytest.approx(2.0 + legs * 3 * 0.25)
    assert body.root.size == (PAPER[legs][0], 0.15, 0.01)
    assert body.n_controls == PAPER[legs][1]
    segments = [link for link in body.links[1:]]
    assert len(segments) == 3 * legs
    assert all(sorted(s.size) == sorted((0.05, 0.025, 0.005)) and s.mass == 0.25 for s in segments)
    for joint in body.controlled:
        assert joint.kind == "revolute"
        assert (joint.lower, joint.upper) == (pytest.approx(-math.pi / 2), pytest.approx(math.pi / 2))
        assert joint.max_effort == 2.5
    for joint in body.growth_joints:
        assert joint.kind == "prismatic" and (joint.lower, joint.upper) == (0.0, 0.075) and joint.max_effort == 50.0


@pytest.mark.parametrize("legs", [4, 6, 8])
def test_pairs_are_029_m_apart_and_inside_the_body(legs):
    body = robot(legs).body(0.0)
    xs = sorted({link.origin[0] for link in body.links if link.name.endswith("coxa")})
    assert np.allclose(np.diff(xs), 0.29)
    assert max(abs(x) for x in xs) <= PAPER[legs][0] / 2


@pytest.mark.parametrize("stage,length", [(0.0, 0.10), (0.5, 0.1375), (1.0, 0.175)])
def test_leg_length_is_010_plus_extension(stage, length):
    m = robot(4)
    body = m.body(stage)
    assert body.extension == pytest.approx(stage * 0.075)
    assert m.growth_quantity(stage) == pytest.approx(length)
    assert leg_tip_offset(body, "leg0l") == pytest.approx(length)
    # The start height is raised by the extension (the authors' reset), feet just above ground.
    assert body.start_height == pytest.approx(0.05 + body.extension + 0.001)


def test_targets_map_unit_outputs_onto_plus_minus_90_degrees():
    body = robot(4).body(1.0)
    unit = np.array([[0.0] * 8, [0.5] * 8, [1.0] * 8])
    targets = body.targets_from_unit(unit)
    assert np.allclose(targets[0], -math.pi / 2) and np.allclose(targets[1], 0) and np.allclose(targets[2], math.pi / 2)
