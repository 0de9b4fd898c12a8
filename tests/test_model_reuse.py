"""A growing robot reuses one compiled model on every backend, with the results of a model
compiled for each body (real engines).

Growth changes a body's start state (leg extension, start height) or its joints' limits and
caps (``morph.grows=range_of_motion|torque``); every backend keys its models by
``Body.structure_key`` and writes those differences into the model it has. Each test runs
a growing robot's stages, there and back, on one simulator and compares every episode
with a fresh simulator per body: bitwise on MuJoCo and pybullet, within DART's declared
tolerance.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from morphdev.episode import EpisodeConfig
from morphdev.plugins import get_registry

STAGES = (0.0, 0.3, 0.7, 1.0, 0.98, 0.7, 0.3, 0.0)  # 0.98: a linear schedule's step
GROWS = ("leg_length", "range_of_motion", "torque")
ENGINES = {"mujoco": "mujoco", "pybullet": "pybullet", "dart": "dartpy"}
EPISODE = EpisodeConfig(control_steps=12)


def simulator(engine: str, **config):
    pytest.importorskip(ENGINES[engine])
    return get_registry().build("simulator", engine, config, prefix="sim", episode=EPISODE)


def morphology(grows: str, legs: int = 4):
    return get_registry().build("morphology", "legged", {"legs": legs, "grows": grows})


def controls(body, seed: int) -> np.ndarray:
    """Three episodes: standing still, random targets, and bang-bang at the target range's ends."""
    k, a = EPISODE.control_steps, body.n_controls
    rng = np.random.default_rng(seed)
    bang = np.repeat((np.arange(k) // 3 % 2)[:, None], a, axis=1) * 1.0
    unit = np.stack([np.full((k, a), 0.5), rng.uniform(0.0, 1.0, (k, a)), bang])
    return body.targets_from_unit(unit)


def same(engine: str, sim, a, b) -> bool:
    if not np.array_equal(a.unstable, b.unstable):
        return False
    if sim.deterministic == "bitwise":
        return np.array_equal(a.front_end, b.front_end, equal_nan=True)
    return bool(np.nanmax(np.abs(a.front_end - b.front_end)) <= sim.deterministic)


@pytest.mark.slow
@pytest.mark.parametrize("grows", GROWS)
@pytest.mark.parametrize("engine", ENGINES)
def test_growing_robot_compiles_once_with_fresh_results(engine, grows):
    morph = morphology(grows)
    reused = simulator(engine)
    try:
        for i, stage in enumerate(STAGES):
            body = morph.body(stage)
            targets = controls(body, seed=i)
            got = reused.simulate_batch(body, targets)
            fresh = simulator(engine)
            try:
                want = fresh.simulate_batch(body, targets)
            finally:
                fresh.close()
            assert not want.unstable.any()
            assert same(engine, reused, got, want), (engine, grows, stage)
        assert reused.compiles == 1
    finally:
        reused.close()


def test_growth_stages_differ_so_the_comparison_can_fail():
    """The stages give different fitness: equal results above are not a stale model's."""
    morph = morphology("leg_length")
    sim = simulator("mujoco")
    a, b = (sim.simulate_batch(morph.body(s), controls(morph.body(s), seed=0)) for s in (0.0, 1.0))
    assert not np.array_equal(a.front_end, b.front_end)


def test_a_new_structure_compiles_a_new_model():
    morph = morphology("leg_length")
    sim = simulator("mujoco")
    body = morph.body(0.5)
    sim.compiled(body)
    sim.compiled(dataclasses.replace(body, friction=0.5))
    sim.compiled(morph.body(0.2))
    assert sim.compiles == 2


def test_structure_key_leaves_out_the_start_state_and_the_named_fields():
    morph = morphology("torque")
    a, b = morph.body(0.0), morph.body(1.0)
    assert a.key() != b.key() and a.structure_key() != b.structure_key()
    assert a.structure_key("max_effort") == b.structure_key("max_effort")
    grown = morphology("leg_length")
    assert grown.body(0.0).structure_key() == grown.body(1.0).structure_key()
    with pytest.raises(ValueError, match="name"):
        a.structure_key("name")


def _fields(model) -> dict:
    """Every array and scalar of an MjModel, its options and statistics."""
    out = {}
    for owner, prefix in ((model, ""), (model.opt, "opt."), (model.stat, "stat.")):
        for name in dir(owner):
            if name.startswith("_"):
                continue
            try:
                value = getattr(owner, name)
            except Exception:
                continue
            if isinstance(value, (np.ndarray, float, int)) and not isinstance(value, bool):
                out[prefix + name] = np.asarray(value)
    return out


@pytest.mark.parametrize("servo", ["vrep", "pd"])
@pytest.mark.parametrize("grows", GROWS)
def test_mujoco_model_fields_are_a_fresh_compiles(servo, grows):
    """A reused model holds bit for bit the fields of the body's own compile (V-REP gains
    from the body's start pose included); only the viewer's stat.center is approximate."""
    from morphdev_plugins.mujoco.compile import build_spec, set_vrep_gains

    morph = morphology(grows)
    sim = simulator("mujoco", servo=servo)
    checked = 0
    for stage in STAGES:
        body = morph.body(stage)
        c = sim.compiled(body)
        model = build_spec(body, sim.config, sim.episode.physics_dt).compile()
        if servo == "vrep":
            stiffness = np.r_[np.full(body.n_controls, sim.config.vrep_stiffness),
                              np.full(len(body.growth_joints), sim.config.vrep_growth_stiffness)]
            set_vrep_gains(model, c.initial_qpos, len(stiffness), stiffness)
        got, want = _fields(c.model), _fields(model)
        assert got.keys() == want.keys()
        for name, value in want.items():
            if name == "stat.center":
                assert np.allclose(got[name], value, atol=5e-3)
            else:
                assert np.array_equal(got[name], value), (name, stage)
            checked += 1
    assert sim.compiles == 1 and checked > 100 * len(STAGES)
