"""learner=cmaes: CMA-ES (pycma) on a torch policy; real torch, real pycma, real MuJoCo."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from morphdev.config import ConfigError
from morphdev.episode import EpisodeConfig, open_loop_inputs
from morphdev.plugins import get_registry

torch = pytest.importorskip("torch")
pytest.importorskip("cma")

INPUTS = open_loop_inputs(EpisodeConfig())
K = np.arange(INPUTS.shape[0])
# A target each policy can approach: a function of the sine input, different per output.
TARGET = 0.5 + 0.4 * np.sign(np.sin(K))[:, None] * np.linspace(-1.0, 1.0, 8)[None, :]


def make(seed: int = 5, n_outputs: int = 8, **section):
    return get_registry().build("learner", "cmaes", {"population": 10, **section}, prefix="learner",
                                n_inputs=2, n_outputs=n_outputs, seed=seed)


def score(outputs: np.ndarray) -> np.ndarray:
    return -np.mean((outputs - TARGET) ** 2, axis=(1, 2))


def generation(learner):
    cand = learner.ask()
    out = cand.outputs(INPUTS)
    learner.tell(score(out))
    return cand.batch.theta.cpu().numpy().copy(), out


@pytest.mark.slow
def test_registers_without_importing_torch_or_cma():
    code = ("import sys, morphdev_plugins.cmaes; from morphdev.plugins import get_registry; "
            "assert 'cmaes' in get_registry().names('learner'); "
            "print('torch' in sys.modules, 'cma' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


@pytest.mark.parametrize("section", [
    {},
    {"hidden": [], "features": "harmonics", "harmonics": 4},
    {"hidden": [8, 4], "activation": "relu", "dtype": "float32"},
])
def test_batched_forward_equals_per_individual_forward(section):
    learner = make(**section)
    cand = learner.ask()
    out = cand.outputs(INPUTS)
    assert out.shape == (10, INPUTS.shape[0], 8)
    assert np.all((out >= 0) & (out <= 1))
    tol = 0.0 if cand.batch.dtype == torch.float64 else 1e-6
    batch = cand.batch
    for i in range(cand.size):
        np.testing.assert_allclose(out[i], batch.forward_one(i, INPUTS), rtol=0, atol=tol)
        # whichever batch a policy is in, its outputs are the same numbers (a replay is a batch of one)
        alone = type(batch)(batch.arch, batch.theta[i:i + 1].cpu().numpy(), dtype=section.get("dtype", "float64"))
        assert np.array_equal(alone.forward(INPUTS)[0], out[i])


@pytest.mark.slow
def test_same_seed_same_candidates_and_global_generators_untouched():
    np_state, torch_state = np.random.get_state()[1].copy(), torch.random.get_rng_state().clone()
    a, b, c = make(seed=3), make(seed=3), make(seed=4)
    outs_a = [generation(a)[1] for _ in range(3)]
    outs_b = [generation(b)[1] for _ in range(3)]
    outs_c = [generation(c)[1] for _ in range(3)]
    assert all(np.array_equal(x, y) for x, y in zip(outs_a, outs_b))
    assert not np.array_equal(outs_a[0], outs_c[0])
    # pycma samples from the learner's own RandomState; torch init runs in fork_rng
    assert np.array_equal(np.random.get_state()[1], np_state)
    assert torch.equal(torch.random.get_rng_state(), torch_state)


@pytest.mark.slow
@pytest.mark.parametrize("population", [10, 4])  # 4: pycma holds index sets as ranges
def test_state_json_round_trip_continues_bit_identically(population):
    straight = make(seed=11, population=population)
    asked_straight = [generation(straight)[0] for _ in range(6)]

    first = make(seed=11, population=population)
    for _ in range(3):
        generation(first)
    saved = json.loads(json.dumps(first.state(), allow_nan=False))  # strict JSON, no pickle anywhere
    resumed = make(seed=11, population=population)
    resumed.load_state(saved)
    asked_resumed = [generation(resumed)[0] for _ in range(3)]
    for x, y in zip(asked_straight[3:], asked_resumed):
        assert np.array_equal(x, y)
    assert resumed.best() == straight.best()
    assert float(resumed.es.sigma) == float(straight.es.sigma)
    assert np.array_equal(resumed.es.C, straight.es.C)


def test_history_column_is_the_step_size_each_generation_was_drawn_with():
    learner = make(sigma=0.3)
    assert learner.history_columns == ("sigma",)
    with pytest.raises(RuntimeError):
        learner.history_values()
    sigmas = []
    for _ in range(4):
        before = float(learner.es.sigma)
        generation(learner)
        sigmas.append(learner.history_values()["sigma"])
        assert sigmas[-1] == before and float(learner.es.sigma) != before  # tell adapts it for the next
    assert sigmas[0] == 0.3


def test_load_state_refuses_another_learner():
    state = make(seed=1).state()
    with pytest.raises(ValueError, match="dimension|seed"):
        make(seed=2).load_state(state)
    with pytest.raises(ValueError, match="format"):
        make(seed=1).load_state({"format": "something else"})


@pytest.mark.slow
def test_improves_on_a_deterministic_target():
    learner = make(seed=0, sigma=0.2)
    best = [score(generation(learner)[1]).max() for _ in range(11)]
    assert max(best[1:]) > best[0] + 0.02, best
    assert learner.best()["fitness"] == pytest.approx(max(best))


def test_best_is_plain_data_and_rebuilds_the_controller():
    learner = make(seed=2, features="harmonics")
    cand = learner.ask()
    out = cand.outputs(INPUTS)
    learner.tell(score(out))
    data = json.loads(json.dumps(learner.best()))
    assert data["architecture"]["features"] == "harmonics" and len(data["params"]) == learner.dimension
    i = int(np.argmax(score(out)))
    replay = type(learner).controller_from(data)
    assert replay.size == 1
    np.testing.assert_array_equal(replay.outputs(INPUTS)[0], out[i])


def test_config_errors_name_the_key():
    reg = get_registry()
    for section, key in (({"population": 1}, "learner.population"), ({"sigma": 0}, "learner.sigma"),
                         ({"features": "fourier"}, "learner.features"), ({"device": "tpu"}, "learner.device"),
                         ({"hidden": [0]}, "learner.hidden")):
        with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
            reg.config("learner", "cmaes", section, "learner")


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device here")
def test_runs_on_gpu():
    cpu, gpu = make(seed=1), make(seed=1, device="cuda")
    np.testing.assert_allclose(cpu.ask().outputs(INPUTS), gpu.ask().outputs(INPUTS), atol=1e-9)


@pytest.mark.slow
def test_short_mujoco_run_improves():
    reg = get_registry()
    if "mujoco" not in reg.names("simulator"):
        pytest.skip("the mujoco plugin is not available")
    pytest.importorskip("mujoco")
    from morphdev.episode import fitness_from

    sim = reg.build("simulator", "mujoco", {}, episode=EpisodeConfig())
    body = reg.build("morphology", "legged", {"legs": 4}).body(1.0)
    learner = make(seed=0, n_outputs=body.n_controls)
    best = []
    for _ in range(8):
        cand = learner.ask()
        res = sim.simulate_batch(body, body.targets_from_unit(cand.outputs(INPUTS)), threads=1)
        fit, _ = fitness_from(res.front_start, res.front_end, res.unstable, EpisodeConfig())
        learner.tell(fit)
        best.append(float(fit.max()))
    sim.close()
    assert max(best[1:]) > best[0], best
    assert learner.best()["fitness"] == pytest.approx(max(best))
