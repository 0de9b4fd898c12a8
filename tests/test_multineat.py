"""learner=multineat: the paper's MultiNEAT 0.12 learner; real MultiNEAT, real MuJoCo."""
from __future__ import annotations

import csv
import dataclasses
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from morphdev.config import ConfigError
from morphdev.episode import EpisodeConfig, fitness_from, open_loop_inputs
from morphdev.plugins import get_registry
from tests.conftest import check_species_columns, run_cli, shipped_option

INPUTS = open_loop_inputs(EpisodeConfig())
K = np.arange(INPUTS.shape[0])
TARGET = 0.5 + 0.4 * np.sign(np.sin(K))[:, None] * np.linspace(-1.0, 1.0, 8)[None, :]
# Without MultiNEAT: both module names fail to import.
BLOCK = "import sys; sys.modules['multineat'] = None; sys.modules['MultiNEAT'] = None; "
# Structure-heavy settings, so that hidden neurons and recurrent links appear within a few epochs
# (the authors' speciation splits a small population into one-genome species that only clone).
GROWTH = {"mutate_add_neuron_prob": 0.9, "recurrent_prob": 0.5, "overall_mutation_rate": 0.5, "population": 40}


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


@pytest.mark.slow
def test_registers_without_multineat_and_names_the_extra_when_used():
    code = BLOCK + (
        "from morphdev.plugins import get_registry; reg = get_registry(); "
        "assert 'multineat' in reg.names('learner'), reg.failed\n"
        "try:\n    reg.build('learner', 'multineat', {}, prefix='learner', n_inputs=2, n_outputs=8, seed=0)\n"
        "except ImportError as err:\n    print(err)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "morphdev[multineat]" in out


# The authors' parameters as the authors' code sets them (docs/paper.md, "The learner's settings"),
# copied here so the test does not read the table it checks.
AUTHORS_TEXT = """
PopulationSize 50, DynamicCompatibility True, MinSpecies 2, MaxSpecies 7,
InnovationsForever True, YoungAgeTreshold 5, YoungAgeFitnessBoost 1.0, SpeciesDropoffAge
50, StagnationDelta 0.0, OldAgeTreshold 30, OldAgePenalty 1.0, KillWorstAge 40,
SurvivalRate 0.3, CrossoverRate 0.6, KillWorstSpeciesEach 20, OverallMutationRate 0.1,
MultipointCrossoverRate 0.5, RouletteWheelSelection False, InterspeciesCrossoverRate 0.001,
DetectCompetetiveCoevolutionStagnation True, RecurrentProb 0.1, SplitRecurrent True,
MutateAddLinkProb 0.5, RecurrentLoopProb 0.01, MutateRemLinkProb 0.01,
MutateAddNeuronProb 0.5, SplitLoopedRecurrent False, MutateAddLinkFromBiasProb 0.0,
MutateRemSimpleNeuronProb 0.0, MutateWeightsProb 0.5, MutateWeightsSevereProb 0.1,
WeightMutationRate 0.9, WeightMutationMaxPower 1.0, WeightReplacementMaxPower 1.0,
MutateActivationAProb 0.0, MutateActivationBProb 0.0, ActivationAMutationMaxPower 0.0,
ActivationBMutationMaxPower 0.0, TimeConstantMutationMaxPower 0.0, BiasMutationMaxPower
1.0, MutateNeuronTimeConstantsProb 0.0, MutateNeuronBiasesProb 0.1, MaxWeight 10.0,
MinNeuronBias -10.0, MaxNeuronBias 10.0, EliteFraction 0.02, ExcessCoeff 1.0,
DisjointCoeff 1.0, BiasDiffCoeff 2.0, CompatTreshold 2.0, WeightDiffCoeff 2.0,
ActivationADiffCoeff 0.0, ActivationBDiffCoeff 0.0, TimeConstantDiffCoeff 0.0,
CompatTresholdModifier 0.1, ActivationFunctionDiffCoeff 0.0,
CompatTreshChangeInterval_Generations 1, MinActivationA 1.0, MaxActivationA 1.0,
MinActivationB 0.0, MaxActivationB 0.0, ActivationFunction_UnsignedSigmoid_Prob 1.0 (every
other activation function 0.0).
"""


def authors_parameters() -> dict:
    pairs = re.findall(r"\b([A-Z]\w+)\s+(True|False|-?\d+(?:\.\d+)?)\b", AUTHORS_TEXT)
    values = {name: (text == "True") if text in ("True", "False") else float(text) for name, text in pairs}
    assert len(values) == len(pairs) == 62  # the parser read every pair, none twice
    return values


def test_every_authors_parameter_reaches_multineat():
    p = make(population=50).parameters
    expected = authors_parameters()
    wrong = {name: (getattr(p, name), value) for name, value in expected.items() if getattr(p, name) != value}
    assert not wrong, f"(learner's, authors') values differ: {wrong}"
    # "every other activation function 0.0": every such field MultiNEAT has, not just the listed one
    probs = [n for n in dir(p) if n.startswith("ActivationFunction_") and n.endswith("_Prob")]
    assert len(probs) >= 12
    assert all(getattr(p, n) == 0.0 for n in probs if n != "ActivationFunction_UnsignedSigmoid_Prob")


def test_named_keys_and_params_override_the_table():
    p = make(crossover_rate=0.2, params={"OldAgePenalty": 0.5, "TournamentSize": 3}).parameters
    assert (p.CrossoverRate, p.OldAgePenalty, p.TournamentSize) == (0.2, 0.5, 3)
    assert (p.YoungAgeFitnessBoost, p.WeightDiffCoeff, p.PopulationSize) == (1.0, 2.0, 20)  # the rest stays


def test_yaml_matches_schema():
    from morphdev_plugins.multineat import MultineatConfig

    data = shipped_option("learner", "multineat")
    assert data.pop("name") == "multineat"
    defaults = MultineatConfig()
    assert set(data) == {f.name for f in dataclasses.fields(MultineatConfig)}
    assert {k: v for k, v in data.items() if v != getattr(defaults, k)} == {}


@pytest.mark.slow
def test_multineat_0_12_never_applies_kill_worst_or_coevolution_stagnation():
    """Why learner=neat leaves kill_worst_species_each off: MultiNEAT has the parameters but
    its Epoch never reads them (a run with them at extreme values is the same run)."""
    def digest(**section):
        learner = make(seed=2, **GROWTH, **section)
        oldest = 0
        for _ in range(30):
            generation(learner)
            species = learner.population.Species
            if len(species) >= 3:
                oldest = max(oldest, min(s.AgeGens() for s in species))
        return learner.digest(), oldest

    base, oldest = digest()
    assert oldest >= 2  # several species older than kill_worst_age=1 for many generations
    assert digest(kill_worst_species_each=1, kill_worst_age=1)[0] == base
    assert digest(kill_worst_species_each=0, params={"DetectCompetetiveCoevolutionStagnation": False})[0] == base
    assert digest(params={"YoungAgeFitnessBoost": 1.5})[0] != base  # a parameter that is read changes the run


@pytest.mark.parametrize("section, direction", [
    ({}, +1),  # the authors' distances split 40 genomes into more than 7 species: the threshold rises
    # every distance 0: one species, so the threshold falls to MultiNEAT's floor MinCompatTreshold 0.2
    ({"compat_threshold": 0.5, "params": {"WeightDiffCoeff": 0.0, "BiasDiffCoeff": 0.0, "ExcessCoeff": 0.0,
                                          "DisjointCoeff": 0.0}}, -1),
], ids=["rising", "falling-to-floor"])
def test_history_values_follow_the_dynamic_threshold(section, direction):
    learner = make(seed=6, **{**GROWTH, **section})
    with pytest.raises(RuntimeError):
        learner.history_values()
    rows = []
    for _ in range(8):
        generation(learner)
        rows.append(learner.history_values())
    assert all(list(r) == list(learner.history_columns) for r in rows)
    check_species_columns(rows, modifier=0.1, floor=0.2, low=2, high=7)
    thresholds = [r["compat_threshold"] for r in rows]
    assert thresholds[0] == learner.config.compat_threshold
    assert np.sign(thresholds[-1] - thresholds[0]) == direction
    if direction < 0:
        assert thresholds[-1] == 0.2 and all(r["species"] == 1 for r in rows)


@pytest.mark.slow
def test_short_run_writes_the_learner_columns(tmp_path):
    pytest.importorskip("multineat")
    run = tmp_path / "run"
    out = run_cli("learner=multineat", "generations=4", "learner.population=8", "growth.until=2", "record=false",
                  f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    with open(run / "history.csv", newline="") as fh:
        reader = csv.DictReader(fh)
        rows = list(reader)
    assert reader.fieldnames[-3:] == ["species", "compat_threshold", "species_removed"]
    typed = [{"species": int(r["species"]), "compat_threshold": float(r["compat_threshold"]),
              "species_removed": int(r["species_removed"])} for r in rows]
    assert len(typed) == 4
    check_species_columns(typed, modifier=0.1, floor=0.2, low=2, high=7)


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


@pytest.mark.slow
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


@pytest.mark.slow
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
    learner = make(seed=9, **GROWTH)
    generation(learner)
    state = learner.state()
    with pytest.raises(ValueError, match="did not reproduce"):  # another config: the replay diverges
        make(seed=9, **{**GROWTH, "crossover_rate": 0.1}).load_state(state)
    with pytest.raises(ValueError, match="seed"):
        make(seed=10).load_state(state)


@pytest.mark.slow
def test_improves_on_a_deterministic_target():
    # The authors' population: at 20 their speciation leaves one-genome species that only clone.
    learner = make(seed=0, population=50)
    best = [score(generation(learner)).max() for _ in range(11)]
    assert max(best[1:]) > best[0] + 0.01, best
    assert learner.best()["fitness"] == pytest.approx(max(best))


@pytest.mark.slow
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


@pytest.mark.slow
def test_short_mujoco_run_improves():
    reg = get_registry()
    if "mujoco" not in reg.names("simulator"):
        pytest.skip("the mujoco plugin is not available")
    pytest.importorskip("mujoco")
    ep = EpisodeConfig()
    sim = reg.build("simulator", "mujoco", {}, episode=ep)
    body = reg.build("morphology", "legged", {"legs": 4}).body(1.0)
    # The authors' population: with their compatibility coefficients a small population
    # splits into one-genome species that mostly copy themselves (docs/learners.md).
    learner = make(seed=0, population=50, n_outputs=body.n_controls)
    best = []
    for _ in range(6):
        cand = learner.ask()
        res = sim.simulate_batch(body, body.targets_from_unit(cand.outputs(INPUTS)), threads=1)
        fit, _ = fitness_from(res.front_start, res.front_end, res.unstable, ep)
        learner.tell(fit)
        best.append(float(fit.max()))
    sim.close()
    assert max(best[1:]) > best[0], best
    assert learner.best()["fitness"] == pytest.approx(max(best))
