"""The numbers of docs/paper.md that are not the robot's (tests/test_morphology.py) or the
learner's parameter table (tests/test_multineat.py): episode timing, network inputs, the
fitness with its 0.16 m head offset on every engine, gravity, friction, the start genome."""
import math

import numpy as np
import pytest

from morphdev.episode import EpisodeConfig, fitness_from, open_loop_inputs
from morphdev.plugins import get_registry


def test_episode_is_30_control_steps_of_100_ms_on_5_ms_physics():
    ep = EpisodeConfig()
    assert (ep.control_steps, ep.control_dt, ep.physics_dt) == (30, 0.1, 0.005)
    assert ep.substeps == 20 and ep.physics_steps == 600 and ep.duration == pytest.approx(3.0)
    assert ep.fitness == "head_x"


def test_inputs_are_two_sin_k_and_a_bias_of_one():
    inputs = open_loop_inputs(EpisodeConfig())
    k = np.arange(30)
    assert np.allclose(inputs[:, 0], 2.0 * np.sin(1.0 * k)) and np.all(inputs[:, 1] == 1.0)


@pytest.mark.parametrize("engine", ["mujoco", "pybullet", "dart"])
def test_a_still_robot_scores_the_heads_start_x_on_every_engine(engine):
    pytest.importorskip({"mujoco": "mujoco", "pybullet": "pybullet", "dart": "dartpy"}[engine])
    reg = get_registry()
    ep = EpisodeConfig(control_steps=5)
    for legs, config in ((4, {}), (6, {"body_center_x": -0.15, "body_size": [0.6, 0.15, 0.01], "body_mass": 4.0})):
        body = reg.build("morphology", "legged", {"legs": legs, **config}, prefix="morph").body(1.0)
        sim = reg.build("simulator", engine, {}, prefix="sim", episode=ep)
        try:
            raw = sim.simulate_batch(body, np.zeros((1, 5, body.n_controls)))
        finally:
            sim.close()
        fit, bad = fitness_from(raw.front_start, raw.front_end, raw.unstable, ep, body.front_x0)
        assert not bad[0]
        assert fit[0] == pytest.approx(0.16, abs=2e-3)  # the head's world x at the start


def test_mujoco_world_gravity_and_friction():
    pytest.importorskip("mujoco")
    reg = get_registry()
    body = reg.build("morphology", "legged", {"legs": 4}).body(0.0)
    assert body.friction == 1.0
    sim = reg.build("simulator", "mujoco", {}, prefix="sim", episode=EpisodeConfig())
    model = sim.compiled(body).model
    assert np.allclose(model.opt.gravity, (0.0, 0.0, -9.81))
    assert np.allclose(model.geom_friction[:, 0], 1.0)
    assert model.opt.timestep == 0.005


@pytest.mark.slow
def test_multineat_start_genome_is_two_inputs_fully_connected_to_2n_sigmoid_outputs():
    pytest.importorskip("multineat", reason="learner=multineat needs the multineat package")
    from morphdev.experiment import N_INPUTS
    from morphdev_plugins.multineat.network import genome_data

    learner = get_registry().build("learner", "multineat", {"population": 50}, prefix="learner",
                                   n_inputs=N_INPUTS, n_outputs=8, seed=0)
    data = [genome_data(g) for g in learner._genomes()]
    assert N_INPUTS == 2 and len(data) == 50
    for g in data:
        types = [n["type"] for n in g["neurons"]]
        assert sum(t in ("input", "bias") for t in types) == 2  # the sine and the bias
        assert types.count("output") == 8 and types.count("hidden") == 0
        outs = [n for n in g["neurons"] if n["type"] == "output"]
        assert all(n["activation"] == "unsigned_sigmoid" for n in outs)
        assert len(g["links"]) == 2 * 8  # fully connected, inputs to outputs
        assert all(abs(link["weight"]) <= 1.0 for link in g["links"])  # randomised in [-1, 1]
    assert len({tuple(link["weight"] for link in g["links"]) for g in data}) == len(data)
