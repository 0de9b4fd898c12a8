"""A run's best.json and summary.json name the body with what the morphology says of itself
(``Morphology.description``): the core knows no morphology's keys."""
from __future__ import annotations

import pytest

from morphdev.config import ConfigError
from morphdev.experiment import _description, make_part, morphology_facts, plan
from morphdev.replay import compose_config
from morphdev_plugins.legged import LeggedMorphology


class Plain(LeggedMorphology):
    """The legged body, describing nothing of itself (as a morphology without description())."""

    def description(self) -> dict:
        return {}


class Greedy(LeggedMorphology):
    """A description that would overwrite what the run writes."""

    def description(self) -> dict:
        return {"legs": 4, "fitness": 1.0, "leg_length_m": 0.1}


def parts(overrides):
    p = plan(compose_config(overrides))
    return p, make_part(p, "growth", "growth")


def test_the_legged_family_describes_its_legs_and_what_grows():
    p, growth = parts(["morph=octopod", "morph.grows=torque"])
    described = _description(p, {"morph": "octopod", "growth": "linear"}, make_part(p, "morphology", "morph"), growth)
    best = described["best"]
    assert list(best)[:4] == ["morph", "morph_plugin", "legs", "grows"]
    assert (best["legs"], best["grows"]) == (8, "torque")
    assert described["summary"]["legs"] == 8


def test_a_morphology_that_says_nothing_of_itself_gets_no_legs_key():
    p, growth = parts(["morph=hexapod"])
    best = _description(p, {}, Plain(p.configs["morph"]), growth)["best"]
    assert "legs" not in best and "grows" not in best
    assert best["morph_plugin"] == "legged"


def test_a_description_that_sets_the_runs_own_keys_is_refused_in_one_line():
    p, _ = parts([])
    with pytest.raises(ConfigError) as err:
        morphology_facts(Greedy(p.configs["morph"]), "greedy")
    assert str(err.value) == ("morphology greedy: description() sets fitness, leg_length_m, which the run writes "
                              "itself into best.json and summary.json; give those facts other names")
