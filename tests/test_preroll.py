"""The episode's preroll (``episode.preroll_steps``): physics steps at zero targets before the
first control step, as the authors' episode starts; on every engine, every MuJoCo path."""
from __future__ import annotations

import numpy as np
import pytest

from morphdev.checkpoint import fingerprint
from morphdev.episode import EpisodeConfig
from morphdev.plugins import get_registry

ENGINES = [e for e in ("mujoco", "pybullet", "dart", "ode") if e in get_registry().names("simulator")]


def build(engine: str, preroll: int, **config):
    return get_registry().build("simulator", engine, config, prefix="sim", episode=EpisodeConfig(preroll_steps=preroll))


def body_and_trot():
    morph = get_registry().build("morphology", "legged", {"legs": 4}, prefix="morph")
    body = morph.body(1.0)
    k = EpisodeConfig().control_steps
    trot = np.sin(np.arange(k) * 0.9)[:, None] * np.resize([0.5, -0.3, -0.5, 0.3], body.n_controls)
    return body, trot


@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES)
def test_the_preroll_runs_at_zero_targets_before_the_first_control_step(engine):
    body, trot = body_and_trot()
    without, with_ = build(engine, 0), build(engine, 10)
    try:
        a = without.simulate_batch(body, trot[None])
        b = with_.simulate_batch(body, trot[None])
        probe = with_.probe_joint(body, body.controlled[0].name, trot)
    finally:
        without.close()
        with_.close()
    assert np.array_equal(a.front_start, b.front_start)  # measured before the preroll
    assert not np.allclose(a.front_end, b.front_end)  # the gait starts 50 ms later, from where the preroll left it
    ep = EpisodeConfig()
    assert len(probe.positions) == 10 + ep.physics_steps
    assert np.abs(probe.positions[:10]).max() < 0.02  # held at its zero target, before the trot moves it
    assert np.abs(probe.positions[10:]).max() > 0.1


@pytest.mark.slow
def test_every_mujoco_path_gives_the_same_bits_with_a_preroll():
    body, trot = body_and_trot()
    targets = np.stack([trot, -trot, 0.5 * trot])
    ends = []
    for path in ("rollout", "batch", "python"):
        sim = build("mujoco", 10, batch_path=path)
        try:
            ends.append(sim.simulate_batch(body, targets).front_end)
        finally:
            sim.close()
    assert np.array_equal(ends[0], ends[1]) and np.array_equal(ends[0], ends[2])


def test_no_preroll_keeps_every_fingerprint():
    """A config without the key (an older run's) and one with preroll 0 are the same run."""
    old = {"episode": {"control_steps": 30}, "seed": 0}
    assert fingerprint(old) == fingerprint({"episode": {"control_steps": 30, "preroll_steps": 0}, "seed": 0})
    assert fingerprint(old) != fingerprint({"episode": {"control_steps": 30, "preroll_steps": 10}, "seed": 0})


def test_a_negative_preroll_is_refused():
    from morphdev.config import ConfigError
    from morphdev.experiment import plan
    from morphdev.replay import compose_config

    with pytest.raises(ConfigError, match=r"episode.preroll_steps=-1: must be >= 0"):
        plan(compose_config(["episode.preroll_steps=-1"]))
