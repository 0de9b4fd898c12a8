"""learner=multineat: the paper's MultiNEAT 0.12 learner; real MultiNEAT, real MuJoCo."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from morphdev.config import ConfigError
from morphdev.episode import EpisodeConfig, fitness_from, open_loop_inputs
from morphdev.registry import get_registry

INPUTS = open_loop_inputs(EpisodeConfig())
K = np.arange(INPUTS.shape[0])
TARGET = 0.5 + 0.4 * np.sign(np.sin(K))[:, None] * np.linspace(-1.0, 1.0, 8)[None, :]
# Without MultiNEAT: both module names fail to import.
BLOCK = "import sys; sys.modules['multineat'] = None; sys.modules['MultiNEAT'] = None; "
# Structure-heavy settings, so that hidden neurons and recurrent links appear within a few epochs.
GROWTH = {"mutate_add_neuron_prob": 0.9, "recurrent_prob": 0.5, "overall_mutation_rate": 0.5}


def make(seed: int = 5, n_outputs: int = 8, **section):
    pytest.importorskip("multineat")
    return get_registry().build("learner", "multineat", {"population": 20, **section}, prefix="learner",
                                n_inputs=2, n_outputs=n_outputs, seed=seed)


def score(outputs: np.ndarray) -> np.ndarray:
    return 1.0 - np.mean((outputs - TARGET) ** 2, axis=(1, 2))


def generation(learner) -> np.ndarray:
    out = learner.ask().outputs(INPUTS)
    learner.tell(score(out))
    return out


def test_registers_without_multineat_and_names_the_extra_when_used():
    code = BLOCK + (
        "from morphdev.registry import get_registry; reg = get_registry(); "
        "assert 'multineat' in reg.names('learner'), reg.failed\n"
        "try:\n    reg.build('learner', 'multineat', {}, prefix='learner', n_inputs=2, n_outputs=8, seed=0)\n"
        "except ImportError as err:\n    print(err)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "morphdev[multineat]" in out


def test_defaults_are_the_authors_parameters():
    learner = make(population=50)
    p = learner.parameters
    assert (p.PopulationSize, p.MinSpecies, p.MaxSpecies, p.CompatTreshold, p.SurvivalRate) == (50, 2, 7, 2.0, 0.3)
    assert (p.CrossoverRate, p.OverallMutationRate, p.MutateAddLinkProb, p.MutateAddNeuronProb) == (0.6, 0.1, 0.5, 0.5)
    assert (p.MutateRemLinkProb, p.RecurrentProb, p.MutateWeightsProb, p.MutateWeightsSevereProb) == (0.01, 0.1, 0.5, 0.1)
    assert (p.WeightMutationRate, p.WeightMutationMaxPower, p.MaxWeight, p.EliteFraction) == (0.9, 1.0, 10.0, 0.02)
    assert (p.YoungAgeTreshold, p.OldAgeTreshold, p.SpeciesDropoffAge) == (5, 30, 50)
    assert (p.KillWorstSpeciesEach, p.KillWorstAge, p.DynamicCompatibility) == (20, 40, True)
    genome = learner.ask().genomes[0]
    assert [n["type"] for n in genome["neurons"][:2]] == ["input", "bias"]
    assert all(n["activation"] == "unsigned_sigmoid" for n in genome["neurons"][2:])
    assert all(-1.0 <= link["weight"] <= 1.0 for link in genome["links"])


def test_numpy_network_equals_multineat_activation():
    from morphdev_plugins.multineat.learner import multineat_outputs

    learner = make(seed=3, **GROWTH)
    for _ in range(10):
        generation(learner)
    cand = learner.ask()
    hidden = sum(sum(n["type"] == "hidden" for n in g["neurons"]) for g in cand.genomes)
    recurrent = sum(sum(link["recurrent"] for link in g["links"]) for g in cand.genomes)
    assert hidden > 0 and recurrent > 0  # the comparison covers hidden neurons and recurrent links
    ours = cand.outputs(INPUTS)
    for i, genome in enumerate(learner._asked):
        np.testing.assert_allclose(ours[i], multineat_outputs(genome, INPUTS), rtol=0, atol=1e-12)
    native = make(seed=3, network="multineat", **GROWTH)
    for _ in range(10):
        generation(native)
    np.testing.assert_allclose(native.ask().outputs(INPUTS), ours, rtol=0, atol=1e-12)


def test_same_seed_same_outputs():
    a, b, c = make(seed=7), make(seed=7), make(seed=8)
    outs_a = [generation(a) for _ in range(4)]
    outs_b = [generation(b) for _ in range(4)]
    assert all(np.array_equal(x, y) for x, y in zip(outs_a, outs_b))
    assert not np.array_equal(outs_a[0], generation(c))


def test_state_json_round_trip_continues_identically():
    straight = make(seed=9, **GROWTH)
    outs = [generation(straight) for _ in range(6)]
    first = make(seed=9, **GROWTH)
    for _ in range(3):
        generation(first)
    saved = json.loads(json.dumps(first.state(), allow_nan=False))
    resumed = make(seed=9, **GROWTH)
    resumed.load_state(saved)
    for expected in outs[3:]:
        np.testing.assert_array_equal(generation(resumed), expected)
    assert resumed.digest() == straight.digest()
    assert resumed.best() == straight.best()


def test_load_state_detects_a_population_that_does_not_replay():
    learner = make(seed=9)
    generation(learner)
    state = learner.state()
    with pytest.raises(ValueError, match="did not reproduce"):
        make(seed=9, crossover_rate=0.1).load_state(state)  # another config: the replay diverges
    with pytest.raises(ValueError, match="seed"):
        make(seed=10).load_state(state)


def test_improves_on_a_deterministic_target():
    learner = make(seed=0)
    best = [score(generation(learner)).max() for _ in range(11)]
    assert max(best[1:]) > best[0] + 0.01, best
    assert learner.best()["fitness"] == pytest.approx(max(best))


def test_best_rebuilds_the_network_without_multineat(tmp_path):
    learner = make(seed=4, **GROWTH)
    for _ in range(5):
        generation(learner)
    data = learner.best()
    expected = type(learner).controller_from(data).outputs(INPUTS)[0]
    (tmp_path / "best.json").write_text(json.dumps(data))
    np.save(tmp_path / "expected.npy", expected)
    code = BLOCK + (
        "import json, numpy as np; from morphdev.episode import EpisodeConfig, open_loop_inputs; "
        "from morphdev_plugins.multineat import MultineatLearner; "
        f"data = json.load(open({str(tmp_path / 'best.json')!r})); "
        "out = MultineatLearner.controller_from(data).outputs(open_loop_inputs(EpisodeConfig()))[0]; "
        f"assert np.array_equal(out, np.load({str(tmp_path / 'expected.npy')!r})); print('ok')"
    )
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "ok"
    # and the stored MultiNEAT genome is the same network
    import multineat

    from morphdev_plugins.multineat.learner import multineat_outputs

    genome = multineat.Genome()
    genome.Deserialize(data["multineat_genome"])
    np.testing.assert_allclose(multineat_outputs(genome, INPUTS), expected, rtol=0, atol=1e-12)


def test_config_errors():
    reg = get_registry()
    for section, key in (({"population": 1}, "learner.population"), ({"crossover_rate": 1.5}, "learner.crossover_rate"),
                         ({"min_species": 5, "max_species": 3}, "learner.max_species"),
                         ({"params": {"MinSpecies": 3}}, "learner.params.MinSpecies")):
        with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
            reg.config("learner", "multineat", section, "learner")
    with pytest.raises(ConfigError, match="NoSuchField"):
        make(params={"NoSuchField": 1.0})


def test_short_mujoco_run_improves():
    reg = get_registry()
    if "mujoco" not in reg.names("simulator"):
        pytest.skip("the mujoco plugin is not available")
    pytest.importorskip("mujoco")
    ep = EpisodeConfig()
    sim = reg.build("simulator", "mujoco", {}, episode=ep)
    body = reg.build("morphology", "legged", {"legs": 4}).body(1.0)
    learner = make(seed=0, population=10, n_outputs=body.n_controls)
    best = []
    for _ in range(8):
        cand = learner.ask()
        res = sim.simulate_batch(body, body.targets_from_unit(cand.outputs(INPUTS)), threads=1)
        fit, _ = fitness_from(res.front_start, res.front_end, res.unstable, ep)
        learner.tell(fit)
        best.append(float(fit.max()))
    sim.close()
    assert max(best[1:]) > best[0], best
    assert learner.best()["fitness"] == pytest.approx(max(best))
