"""The NEAT learner on neat-python 2.0.0: exact network semantics, seeding, plain-data resume.

The unit tests use a cheap deterministic fitness (a function of the outputs); one short
test runs the real MuJoCo backend.
"""
from __future__ import annotations

import csv
import dataclasses
import json
import math
import random

import numpy as np
import pytest

neat = pytest.importorskip("neat")

from morphdev.config import ConfigError  # noqa: E402
from morphdev.episode import EpisodeConfig, open_loop_inputs  # noqa: E402
from morphdev.plugins import get_registry  # noqa: E402
from morphdev_plugins.neat import NeatConfig, NeatLearner  # noqa: E402
from morphdev_plugins.neat.network import NeatCandidates, compile_genome, usigmoid_activation  # noqa: E402
from morphdev_plugins.neat.state import genome_from_data, genome_from_rows, genome_to_data, genome_to_rows  # noqa: E402
from neat.graphs import creates_cycle  # noqa: E402
from tests.conftest import check_species_columns, shipped_option  # noqa: E402

INPUTS = open_loop_inputs(EpisodeConfig())  # [30, 2]: 2 sin(k), 1


def make(population=20, n_outputs=16, seed=0, **kw) -> NeatLearner:
    return get_registry().build("learner", "neat", {"population": population, **kw},
                                n_inputs=2, n_outputs=n_outputs, seed=seed)


def toy_fitness(out: np.ndarray) -> np.ndarray:
    """Deterministic, cheap, rewards structure: outputs following a phase-shifted sine."""
    k = np.arange(out.shape[1])
    phase = np.linspace(0, np.pi, out.shape[2])
    target = 0.5 + 0.4 * np.sin(k[:, None] + phase[None, :])
    return -np.mean((out - target) ** 2, axis=(1, 2))


def run(learner: NeatLearner, generations: int) -> list[np.ndarray]:
    outs = []
    for _ in range(generations):
        out = learner.ask().outputs(INPUTS)
        outs.append(out)
        learner.tell(toy_fitness(out))
    return outs


@pytest.fixture(scope="module")
def evolved() -> NeatLearner:
    """A learner after enough generations to have hidden nodes and recurrent links."""
    learner = make(population=30, seed=6)  # a seed whose population has cycles by then
    run(learner, 12)
    return learner


def neat_outputs(learner: NeatLearner, genome, inputs: np.ndarray, activations: int = 2) -> np.ndarray:
    """neat-python's own RecurrentNetwork: flush, set inputs, activate n times, per step."""
    net = neat.nn.RecurrentNetwork.create(genome, learner.neat_config)
    rows = []
    for u in inputs:
        net.reset()
        for _ in range(activations):
            out = net.activate(list(u))
        rows.append(out)
    return np.array(rows)


# ---------------------------------------------------------------------------- config
def test_yaml_matches_schema():
    data = shipped_option("learner", "neat")
    assert data.pop("name") == "neat"
    defaults = NeatConfig()
    assert set(data) == {f.name for f in dataclasses.fields(NeatConfig)}
    for key, value in data.items():
        assert value == getattr(defaults, key), key
    assert defaults.population == 50


@pytest.mark.parametrize("section, key", [
    ({"population": 1}, "learner.population"),
    ({"conn_add_prob": 1.5}, "learner.conn_add_prob"),
    ({"survival_threshold": 0.0}, "learner.survival_threshold"),
    ({"activation": "tanh"}, "learner.activation"),
    ({"min_species": 5, "max_species": 3}, "learner.max_species"),
    ({"weight_mutate_rate": 0.95, "weight_replace_rate": 0.1}, "learner.weight_replace_rate"),
])
def test_bad_values_name_the_key(section, key):
    with pytest.raises(ConfigError) as err:
        get_registry().config("learner", "neat", section, prefix="learner")
    assert str(err.value).startswith(key) and "\n" not in str(err.value)


def test_generated_neat_config_follows_the_settings():
    learner = make(population=12, n_outputs=8)
    nc = learner.neat_config
    gc = nc.genome_config
    assert nc.pop_size == 12 and gc.num_inputs == 2 and gc.num_outputs == 8
    assert gc.feed_forward is False
    assert nc.reproduction_config.survival_threshold == 0.3
    assert gc.conn_add_prob == 0.5 and gc.node_add_prob == 0.5 and gc.conn_delete_prob == 0.01
    assert gc.weight_max_value == 10.0 and gc.weight_min_value == -10.0
    # The seed genome: every input to every output, no self-loops, weights in [-1, 1].
    for g in learner.population.values():
        assert set(g.connections) == {(i, o) for i in (-1, -2) for o in range(8)}
        assert all(-1.0 <= c.weight <= 1.0 for c in g.connections.values())
        assert all(n.activation == "usigmoid" and n.bias == 0.0 and n.response == 1.0 for n in g.nodes.values())
    assert NeatLearner.library_version() == "2.0.0"


# The authors' MultiNEAT values (docs/paper.md) that neat-python or the plugin can
# hold, and where each one ends up; docs/learners.md explains the rest.
AUTHORS_MAPPED = [
    ("PopulationSize", 50, lambda nc, cfg: nc.pop_size),
    ("CompatTreshold", 2.0, lambda nc, cfg: nc.species_set_config.compatibility_threshold),
    ("WeightDiffCoeff", 2.0, lambda nc, cfg: nc.genome_config.compatibility_weight_coefficient),
    ("BiasDiffCoeff", 2.0, lambda nc, cfg: nc.genome_config.compatibility_weight_coefficient),
    ("DisjointCoeff", 1.0, lambda nc, cfg: nc.genome_config.compatibility_disjoint_coefficient),
    ("ExcessCoeff", 1.0, lambda nc, cfg: nc.genome_config.compatibility_disjoint_coefficient),
    ("DynamicCompatibility", True, lambda nc, cfg: cfg.dynamic_compatibility),
    ("MinSpecies", 2, lambda nc, cfg: cfg.min_species),
    ("MaxSpecies", 7, lambda nc, cfg: cfg.max_species),
    ("CompatTresholdModifier", 0.1, lambda nc, cfg: cfg.compatibility_modifier),
    ("SurvivalRate", 0.3, lambda nc, cfg: nc.reproduction_config.survival_threshold),
    ("EliteFraction", 0.02, lambda nc, cfg: nc.reproduction_config.elitism / nc.pop_size),
    ("SpeciesDropoffAge", 50, lambda nc, cfg: nc.stagnation_config.max_stagnation),
    ("MutateAddLinkProb", 0.5, lambda nc, cfg: nc.genome_config.conn_add_prob),
    ("MutateAddNeuronProb", 0.5, lambda nc, cfg: nc.genome_config.node_add_prob),
    ("MutateRemLinkProb", 0.01, lambda nc, cfg: nc.genome_config.conn_delete_prob),
    ("MutateRemSimpleNeuronProb", 0.0, lambda nc, cfg: nc.genome_config.node_delete_prob),
    ("WeightMutationRate", 0.9, lambda nc, cfg: nc.genome_config.weight_mutate_rate),
    ("MutateWeightsSevereProb", 0.1, lambda nc, cfg: nc.genome_config.weight_replace_rate),
    # a re-drawn weight comes from the initial distribution, uniform in mean +- 2 stdev
    ("WeightReplacementMaxPower", 1.0, lambda nc, cfg: 2 * nc.genome_config.weight_init_stdev),
    ("WeightMutationMaxPower", 1.0, lambda nc, cfg: nc.genome_config.weight_mutate_power * math.sqrt(3)),
    ("MaxWeight", 10.0, lambda nc, cfg: nc.genome_config.weight_max_value),
    ("-MaxWeight", -10.0, lambda nc, cfg: nc.genome_config.weight_min_value),
    ("MaxNeuronBias", 10.0, lambda nc, cfg: nc.genome_config.bias_max_value),
    ("MinNeuronBias", -10.0, lambda nc, cfg: nc.genome_config.bias_min_value),
    ("MinActivationA", 1.0, lambda nc, cfg: nc.genome_config.response_min_value),
    ("MaxActivationA", 1.0, lambda nc, cfg: nc.genome_config.response_max_value),
    ("MutateActivationAProb", 0.0, lambda nc, cfg: nc.genome_config.response_mutate_rate),
    ("ActivationFunction_UnsignedSigmoid_Prob", 1.0,
     lambda nc, cfg: float(nc.genome_config.activation_options == ["usigmoid"])),
    ("MutateNeuronActivationTypeProb (unset: 0)", 0.0, lambda nc, cfg: nc.genome_config.activation_mutate_rate),
    # MultiNEAT 0.12 never applies KillWorstSpeciesEach (tests/test_multineat.py): neither does the plugin
    ("KillWorstSpeciesEach (inert in MultiNEAT 0.12)", 0, lambda nc, cfg: cfg.kill_worst_species_each),
]


@pytest.mark.parametrize("name, value, where", AUTHORS_MAPPED, ids=[m[0] for m in AUTHORS_MAPPED])
def test_defaults_map_the_authors_values(name, value, where):
    learner = get_registry().build("learner", "neat", {}, n_inputs=2, n_outputs=8, seed=0)
    assert where(learner.neat_config, learner.config) == pytest.approx(value, rel=1e-5), name


def test_weight_coefficient_gives_multineats_distance_for_genomes_of_one_structure():
    """compatibility_weight_coefficient 2.0 is WeightDiffCoeff 2.0 and BiasDiffCoeff 2.0: for
    genomes with the same links and nodes both libraries compute the same distance."""
    mn = get_registry().build("learner", "multineat", {}, prefix="learner", n_inputs=2, n_outputs=8, seed=3)
    a, b = [g for s in mn.population.Species for g in s.Individuals][:2]
    ours = make(n_outputs=8)
    key = {1: -1, 2: -2, **{3 + j: j for j in range(8)}}  # MultiNEAT's neuron ids -> neat-python's keys

    def as_neat(genome):
        g = genome_from_data(genome_to_data(next(iter(ours.population.values()))), ours.neat_config.genome_config)
        for link in genome.LinkGenes:
            g.connections[(key[link.FromNeuronID], key[link.ToNeuronID])].weight = link.Weight
        for n in genome.NeuronGenes:
            if key[n.ID] >= 0:
                g.nodes[key[n.ID]].bias = n.Bias
        return g

    expected = a.CompatibilityDistance(b, mn.parameters)
    assert expected > 0.5  # weights and biases differ
    assert as_neat(a).distance(as_neat(b), ours.neat_config.genome_config) == pytest.approx(expected, rel=1e-12)


def test_usigmoid_is_the_unsigned_sigmoid_and_neat_sigmoid_is_steeper():
    for x in np.linspace(-8, 8, 33):
        assert usigmoid_activation(x) == pytest.approx(1.0 / (1.0 + math.exp(-x)), abs=1e-15)
    sig = neat.activations.sigmoid_activation
    assert sig(1.0) == pytest.approx(1.0 / (1.0 + math.exp(-5.0)))  # why ours is registered
    assert usigmoid_activation(-1000.0) == pytest.approx(0.0) and usigmoid_activation(1000.0) == 1.0


# ---------------------------------------------------------------------------- network
@pytest.mark.slow
def test_batched_outputs_equal_neat_recurrent_network(evolved):
    genomes = list(evolved.population.values())
    hidden = sum(len(g.nodes) > 16 for g in genomes)
    cyclic = sum(any(creates_cycle([e for e in links if e != k], k) for k in links)
                 for links in ([k for k, c in g.connections.items() if c.enabled] for g in genomes))
    cands = evolved.ask()
    assert hidden > 0 and cyclic > 0, "the evolved population should exercise hidden nodes and cycles"
    out = cands.outputs(INPUTS)
    assert out.shape == (len(genomes), 30, 16)
    for p, genome in enumerate(genomes):
        np.testing.assert_allclose(out[p], neat_outputs(evolved, genome, INPUTS), rtol=0, atol=1e-12)


def test_survivors_nets_are_reused_and_equal_fresh_compiles():
    """ask() reuses the compiled net of a genome carried over from the last population (an
    elite); every net, reused or new, is the one compiling the genome's data gives."""
    learner = make(population=20, n_outputs=4, seed=2)
    reused = 0
    for _ in range(8):
        before = dict(learner._nets)
        cands = learner.ask()
        assert list(learner._nets) == list(learner.population)  # only this population's are kept
        reused += sum(learner._nets[k] is before[k] for k in learner._nets if k in before)
        gc = learner.neat_config.genome_config
        fresh = NeatCandidates([compile_genome(genome_to_data(learner.population[k]), gc.input_keys, gc.output_keys)
                                for k in learner.population], 2, 4)
        np.testing.assert_array_equal(cands.outputs(INPUTS), fresh.outputs(INPUTS))
        learner.tell(toy_fitness(cands.outputs(INPUTS)))
    assert reused > 0


def test_edge_cases_follow_neat(evolved):
    """Links neat-python treats specially: disabled, self-loops, output as a source, dead ends."""
    from neat.genes import DefaultConnectionGene

    gc = evolved.neat_config.genome_config
    genome = genome_from_data(genome_to_data(next(iter(evolved.population.values()))), gc)
    h = max(genome.nodes) + 1
    genome.nodes[h] = genome.create_node(gc, h)  # hidden node with no inputs: holds 0
    g2 = h + 1
    genome.nodes[g2] = genome.create_node(gc, g2)  # hidden node feeding nothing required

    def link(i, o, w, enabled=True):
        c = DefaultConnectionGene((i, o), innovation=10_000 + len(genome.connections))
        c.weight, c.enabled = w, enabled
        genome.connections[(i, o)] = c

    for key, c in genome.connections.items():
        if key[1] == 0:
            c.enabled = False  # output 0 has no enabled input: neat-python outputs 0.0
    link(h, 1, 2.0)
    link(-1, 2, 0.7)
    link(2, 2, -1.5)  # self-loop on an output
    link(3, 4, 0.9)  # output as a source
    link(-2, g2, 1.1)
    link(g2, g2, 0.3)
    link(5, 6, 3.0, enabled=False)
    nets = [compile_genome(genome_to_data(genome), gc.input_keys, gc.output_keys)]
    for n_act in (1, 2, 4):
        out = NeatCandidates(nets, 2, 16, n_act).outputs(INPUTS)[0]
        ref = neat_outputs(evolved, genome, INPUTS, n_act)
        np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12)
    assert np.all(out[:, 0] == 0.0)


def test_more_activations_follow_neat_too(evolved):
    cfg = dataclasses.replace(evolved.config, activations=3)
    genomes = list(evolved.population.values())[:8]
    gc = evolved.neat_config.genome_config
    nets = [compile_genome(genome_to_data(g), gc.input_keys, gc.output_keys) for g in genomes]
    out = NeatCandidates(nets, 2, 16, cfg.activations).outputs(INPUTS)
    for p, genome in enumerate(genomes):
        np.testing.assert_allclose(out[p], neat_outputs(evolved, genome, INPUTS, 3), rtol=0, atol=1e-12)


def test_policy_equals_batched_outputs(evolved):
    cands = evolved.ask()
    out = cands.outputs(INPUTS)
    policy = cands.policy(3)
    step = np.array([policy(u) for u in INPUTS])
    np.testing.assert_allclose(step, out[3], rtol=0, atol=1e-15)


# ---------------------------------------------------------------------------- seeding
def test_same_seed_same_generations_and_global_random_is_left_alone():
    a, b, c = make(seed=7), make(seed=7), make(seed=8)
    outs_a = run(a, 4)
    outs_b = []
    for _ in range(4):
        random.random()  # other code using Python's random must not change the run
        out = b.ask().outputs(INPUTS)
        outs_b.append(out)
        b.tell(toy_fitness(out))
    for x, y in zip(outs_a, outs_b):
        assert np.array_equal(x, y)
    assert a.best() == b.best()
    assert not np.array_equal(run(c, 1)[0], outs_a[0])
    state = random.getstate()
    run(make(seed=9), 1)
    assert random.getstate() == state


def test_best_is_plain_data_and_replays(evolved):
    learner = make(seed=2)
    outs, told = [], []
    for _ in range(5):
        out = learner.ask().outputs(INPUTS)
        fit = toy_fitness(out)
        outs.append(out)
        told.append(fit)
        learner.tell(fit)
    data = json.loads(json.dumps(learner.best()))
    assert data["fitness"] == max(f.max() for f in told)
    g = data["generation"]
    p = int(np.argmax(told[g]))
    assert told[g][p] == data["fitness"]
    assert all("enabled" not in c for c in data["connections"])
    replay = NeatLearner.controller_from(data)
    assert replay.size == 1
    np.testing.assert_allclose(replay.outputs(INPUTS)[0], outs[g][p], rtol=0, atol=1e-15)


def test_a_long_run_keeps_no_log_that_grows_with_the_generations():
    learner = make(seed=3)
    run(learner, 3)
    genomes = len(learner.population)
    run(learner, 5)
    # neat-python's parent log would hold every genome ever made (8 generations' worth)
    assert len(learner.reproduction.ancestors) <= genomes and len(learner.population) == genomes


# ---------------------------------------------------------------------------- resume
def test_state_json_round_trip_continues_bit_identically():
    straight = make(seed=11)
    outs_straight = run(straight, 6)

    first = make(seed=11)
    outs = run(first, 3)
    text = json.dumps(first.state())
    resumed = make(seed=999)  # the state, not the seed, decides what follows
    resumed.load_state(json.loads(text))
    outs += run(resumed, 3)

    for x, y in zip(outs_straight, outs):
        assert np.array_equal(x, y)
    assert resumed.best() == straight.best()
    assert json.dumps(resumed.state()) == json.dumps(straight.state())


def _as_format_1(state: dict, learner) -> dict:
    """``state`` in the first state format (a dict per gene), as older checkpoints hold it."""
    gc = learner.neat_config.genome_config
    old = json.loads(json.dumps(state))
    old["format"] = "morphdev.neat/1"
    del old["gene_fields"]
    old["population"] = [genome_to_data(genome_from_rows(d, gc)) for d in old["population"]]
    for entry in old["species"]["species"]:
        if "representative_genome" in entry:
            entry["representative_genome"] = genome_to_data(genome_from_rows(entry["representative_genome"], gc))
    return old


def test_a_checkpoint_of_the_first_format_continues_bit_identically():
    straight = make(seed=11)
    outs_straight = run(straight, 6)
    first = make(seed=11)
    outs = run(first, 3)
    state = first.state()
    assert state["gene_fields"]["connections"] == ["in", "out", "innovation", "weight", "enabled"]
    resumed = make(seed=999)
    resumed.load_state(_as_format_1(state, first))
    outs += run(resumed, 3)
    for x, y in zip(outs_straight, outs):
        assert np.array_equal(x, y)
    assert json.dumps(resumed.state()) == json.dumps(straight.state())


def test_gene_rows_hold_what_the_gene_dicts_hold(evolved):
    gc = evolved.neat_config.genome_config
    for g in evolved.population.values():
        assert genome_to_data(genome_from_rows(genome_to_rows(g), gc)) == genome_to_data(g)


def test_reading_the_state_does_not_change_the_run():
    # neat-python's own checkpoint (pickle) consumes a node id; state() must not.
    quiet, chatty = make(seed=5), make(seed=5)
    outs_q = run(quiet, 5)
    outs_c = []
    for _ in range(5):
        chatty.state()
        out = chatty.ask().outputs(INPUTS)
        chatty.state()
        outs_c.append(out)
        chatty.tell(toy_fitness(out))
    for x, y in zip(outs_q, outs_c):
        assert np.array_equal(x, y)


def test_load_state_refuses_foreign_data():
    learner = make(n_outputs=8)
    with pytest.raises(ValueError, match="format"):
        learner.load_state({"format": "cmaes"})
    other = make(n_outputs=16).state()
    with pytest.raises(ValueError, match="outputs"):
        learner.load_state(other)
    mine = learner.state()
    mine["gene_fields"]["nodes"] = mine["gene_fields"]["nodes"][::-1]
    with pytest.raises(ValueError, match="genes hold"):
        learner.load_state(mine)


def test_tell_checks_its_input():
    learner = make(population=6)
    learner.ask()
    with pytest.raises(ValueError, match="6 candidates"):
        learner.tell(np.zeros(5))
    with pytest.raises(ValueError, match="finite"):
        learner.tell(np.array([0, 1, 2, np.nan, 4, 5.0]))


# ---------------------------------------------------------------------------- history.csv columns
@pytest.mark.parametrize("section, direction", [
    ({"compatibility_threshold": 0.3}, +1),  # more than 7 species: the threshold rises
    # every distance 0: one species, so the threshold falls to min_compatibility_threshold 0.2
    ({"compatibility_threshold": 0.5, "compatibility_weight_coefficient": 0.0,
      "compatibility_disjoint_coefficient": 0.0}, -1),
], ids=["rising", "falling-to-floor"])
def test_history_values_follow_the_dynamic_threshold(section, direction):
    learner = make(population=30, seed=2, **section)
    with pytest.raises(RuntimeError):
        learner.history_values()
    rows = []
    for _ in range(8):
        out = learner.ask().outputs(INPUTS)
        learner.tell(toy_fitness(out))
        rows.append(learner.history_values())
    assert all(list(r) == list(learner.history_columns) for r in rows)
    check_species_columns(rows, modifier=0.1, floor=0.2, low=2, high=7)
    thresholds = [r["compat_threshold"] for r in rows]
    assert thresholds[0] == section["compatibility_threshold"]
    assert np.sign(thresholds[-1] - thresholds[0]) == direction
    if direction < 0:
        assert thresholds[-1] == pytest.approx(0.2) and all(r["species"] == 1 for r in rows)


@pytest.mark.parametrize("each", [0, 2])
def test_species_removed_counts_the_killed_species(each):
    # a low threshold: every genome its own species, so none dies any other way in 6 generations
    learner = make(population=30, seed=2, compatibility_threshold=0.3, kill_worst_species_each=each, kill_worst_age=1)
    removed = []
    for _ in range(6):
        out = learner.ask().outputs(INPUTS)
        learner.tell(toy_fitness(out))
        removed.append(learner.history_values()["species_removed"])
    assert removed == ([0, 0, 1, 0, 1, 0] if each else [0] * 6)


@pytest.mark.slow
def test_short_run_writes_the_learner_columns(tmp_path):
    from tests.conftest import run_cli

    run = tmp_path / "run"
    out = run_cli("learner=neat", "generations=4", "learner.population=8", "growth.until=2", "record=false",
                  f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    with open(run / "history.csv", newline="") as fh:
        reader = csv.DictReader(fh)
        rows = list(reader)
    assert reader.fieldnames[-3:] == ["species", "compat_threshold", "species_removed"]
    typed = [{"species": int(r["species"]), "compat_threshold": float(r["compat_threshold"]),
              "species_removed": int(r["species_removed"])} for r in rows]
    assert len(typed) == 4 and typed[0]["compat_threshold"] == 2.0
    check_species_columns(typed, modifier=0.1, floor=0.2, low=2, high=7)


# ---------------------------------------------------------------------------- MuJoCo
@pytest.mark.slow
def test_short_mujoco_run_replays_its_best():
    pytest.importorskip("mujoco")
    from morphdev.episode import fitness_from
    from morphdev.evaluator import SimulatorSpec

    reg = get_registry()
    ep = EpisodeConfig()
    sim = SimulatorSpec("mujoco", {}, dataclasses.asdict(ep)).build()
    body = reg.build("morphology", "legged", {"legs": 4}).body(1.0)
    learner = make(population=6, n_outputs=body.n_controls, seed=3)
    inputs = open_loop_inputs(ep)

    def evaluate(cands):
        res = sim.simulate_batch(body, body.targets_from_unit(cands.outputs(inputs)))
        return fitness_from(res.front_start, res.front_end, res.unstable, ep)[0]

    for _ in range(3):
        fit = evaluate(learner.ask())
        assert np.all(np.isfinite(fit))
        learner.tell(fit)
    best = json.loads(json.dumps(learner.best()))
    assert evaluate(NeatLearner.controller_from(best))[0] == pytest.approx(best["fitness"], abs=1e-9)
    sim.close()


@pytest.mark.slow
def test_importing_the_plugin_does_not_import_neat_python():
    import subprocess
    import sys

    code = "import sys, morphdev_plugins.neat; assert 'neat' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
