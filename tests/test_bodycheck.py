"""Bodies checked before they run (morphdev.bodycheck): every built-in body starts with its
lowest point just above the ground; a body inside the ground, far above it, or with a link
of no mass or a broken inertia is one line naming the morphology and what is wrong."""
from __future__ import annotations

import dataclasses
import math

import pytest

from morphdev.bodycheck import check_body, lowest_point
from morphdev.config import ConfigError
from morphdev.plugins import get_registry


def legged(**config):
    return get_registry().build("morphology", "legged", config, prefix="morph")


@pytest.mark.parametrize("legs", [4, 6, 8])
@pytest.mark.parametrize("layout,clearance", [("scene", 0.0005), ("compact", 0.001)])
def test_every_built_in_body_starts_just_above_the_ground(legs, layout, clearance):
    morph = legged(legs=legs, layout=layout)
    for stage in (0.0, 0.3, 1.0):
        z, _ = lowest_point(morph.body(stage))
        assert z == pytest.approx(clearance, abs=1e-12)
        check_body(morph.body(stage), "legged")


def test_a_body_inside_the_ground_is_refused_in_one_line():
    body = legged().body(1.0)
    sunk = dataclasses.replace(body, start_height=body.start_height - 0.075)
    with pytest.raises(ConfigError) as err:
        check_body(sunk, "morphology tripod at stage 1")
    text = str(err.value)
    assert text.startswith("morphology tripod at stage 1: the body starts 74.5 mm inside the ground")
    assert "\n" not in text
    with pytest.raises(ConfigError, match="mm above the ground"):
        check_body(dataclasses.replace(body, start_height=body.start_height + 0.05), "m")


@pytest.mark.parametrize("field,value,what", [("mass", 0.0, "mass"), ("mass", math.nan, "mass"),
                                              ("inertia", (1e-4, -1e-4, 1e-4), "inertia")])
def test_a_link_without_mass_or_with_a_broken_inertia_is_refused(field, value, what):
    body = legged().body(0.0)
    links = list(body.links)
    links[3] = dataclasses.replace(links[3], **{field: value})
    with pytest.raises(ConfigError, match=rf"m: link {links[3].name} has {what}"):
        check_body(dataclasses.replace(body, links=tuple(links)), "m")
