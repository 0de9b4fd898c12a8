"""The NEAT learner's genes against neat-python's own, bit for bit.

The learner's genome uses :mod:`morphdev_plugins.neat.genes` (copy, crossover and mutation
written out for speed); every draw and every value must be the library's, so a run is the
one neat-python's ``DefaultNodeGene`` / ``DefaultConnectionGene`` would give.
"""
from __future__ import annotations

import random

import pytest

neat = pytest.importorskip("neat")

from neat.genes import DefaultConnectionGene, DefaultNodeGene  # noqa: E402

from morphdev_plugins.neat import learner as learner_module  # noqa: E402
from morphdev_plugins.neat.genes import ConnectionGene, Genome, NodeGene  # noqa: E402
from morphdev_plugins.neat.state import genome_to_rows  # noqa: E402
from tests.test_neat import INPUTS, make, toy_fitness  # noqa: E402


def _fields(gene) -> dict:
    return dict(vars(gene))


def _genome_config(**values):
    """A genome config whose every gene attribute mutates: all branches of the written-out
    methods are taken (perturb, replace, string and bool flips both ways)."""
    learner = make(population=4, n_outputs=3, seed=0)
    gc = learner.neat_config.genome_config
    for name, value in {"weight_mutate_rate": 0.5, "weight_replace_rate": 0.3, "weight_init_type": "gaussian",
                        "enabled_mutate_rate": 0.2, "enabled_rate_to_true_add": 0.3,
                        "enabled_rate_to_false_add": 0.1, "bias_mutate_rate": 0.4, "bias_replace_rate": 0.3,
                        "bias_init_stdev": 1.0, "bias_max_value": 0.5, "bias_min_value": -0.5,
                        "activation_mutate_rate": 0.5, "activation_options": ["sigmoid", "tanh", "relu"],
                        "aggregation_mutate_rate": 0.3, "aggregation_options": ["sum", "max"],
                        "response_mutate_rate": 0.2, "response_mutate_power": 0.5,
                        "response_max_value": 3.0, "response_min_value": -3.0, **values}.items():
        setattr(gc, name, value)
    return gc


def _pair(ours, library, key, rng, innovation=None):
    """The same random gene as our type and as the library's."""
    extra = {} if innovation is None else {"innovation": innovation}
    a, b = ours(key, **extra), library(key, **extra)
    for attr in library._gene_attributes:
        if attr.name in ("activation", "aggregation"):
            v = rng.choice(["sigmoid", "tanh", "relu", "sum", "max"])
        elif attr.name == "enabled":
            v = rng.random() < 0.5
        else:
            v = rng.uniform(-4, 4)
        setattr(a, attr.name, v)
        setattr(b, attr.name, v)
    return a, b


@pytest.mark.parametrize("weight_init_type", ["gaussian", "uniform"])
@pytest.mark.parametrize("ours, library, innovation", [(NodeGene, DefaultNodeGene, None),
                                                        (ConnectionGene, DefaultConnectionGene, 7)])
def test_gene_operations_are_the_librarys(ours, library, innovation, weight_init_type):
    """copy, crossover and mutate give the library's values and leave the global random
    stream where the library leaves it, gene after gene, through every branch."""
    gc = _genome_config(weight_init_type=weight_init_type)
    rng = random.Random(11)
    branches = set()
    for i in range(400):
        key = i if innovation is None else (i, i + 1)
        a1, b1 = _pair(ours, library, key, rng, innovation)
        a2, b2 = _pair(ours, library, key, rng, innovation)
        before = _fields(b1)
        state = random.getstate()
        mine = [a1.copy(), a1.crossover(a2)]
        a1.mutate(gc)
        mine.append(a1)
        after = random.getstate()
        random.setstate(state)
        theirs = [b1.copy(), b1.crossover(b2)]
        b1.mutate(gc)
        theirs.append(b1)
        assert random.getstate() == after
        assert [type(g) for g in mine] == [ours] * 3
        assert [_fields(g) for g in mine] == [_fields(g) for g in theirs]
        assert list(vars(mine[1])) == list(vars(theirs[1]))  # the same attributes in the same order
        for name, value in before.items():
            branches.add((name, value, vars(b1)[name] == value))
    # every attribute that mutates (time_constant never does) was changed in some genes and
    # kept in others; the link flag both ways
    for attr in library._gene_attributes:
        if attr.name != "time_constant":
            assert {kept for name, _, kept in branches if name == attr.name} == {True, False}, attr.name
    if innovation is not None:
        assert {(v, kept) for name, v, kept in branches if name == "enabled"} == {
            (True, True), (True, False), (False, True), (False, False)}


def _library_genes(monkeypatch):
    """Make the learners built next use neat-python's own gene types."""
    build = learner_module.build_neat_config

    def with_library_genes(*args, **kwargs):
        config = build(*args, **kwargs)
        gc = config.genome_config
        gc.node_gene_type, gc.connection_gene_type = DefaultNodeGene, DefaultConnectionGene
        return config

    monkeypatch.setattr(learner_module, "build_neat_config", with_library_genes)


def _snapshot(learner) -> tuple:
    return ([genome_to_rows(g) for g in learner.population.values()], learner._random_state,
            {sid: sorted(s.members) for sid, s in learner.species.species.items()})


@pytest.mark.parametrize("settings", [
    {},
    {"single_structural_mutation": False, "enabled_mutate_rate": 0.05, "bias_mutate_rate": 0.3},
    {"feed_forward": True, "weight_replace_rate": 0.0, "conn_delete_prob": 0.1, "node_delete_prob": 0.05},
])
def test_runs_are_neat_pythons(monkeypatch, settings):
    """Two learners from one seed, ours and one with the library's genes, stay identical
    (every genome's genes, the species, the random state) generation after generation."""
    ours = make(population=30, n_outputs=8, seed=5, **settings)
    _library_genes(monkeypatch)
    library = make(population=30, n_outputs=8, seed=5, **settings)
    assert type(next(iter(ours.population.values()))) is Genome
    gene = next(iter(library.population.values())).nodes
    assert type(next(iter(gene.values()))) is DefaultNodeGene
    for _ in range(25):
        assert _snapshot(ours) == _snapshot(library)
        fitness = toy_fitness(ours.ask().outputs(INPUTS))
        library.ask()
        ours.tell(fitness)
        library.tell(fitness)
    assert _snapshot(ours) == _snapshot(library)
    sizes = [len(g.nodes) for g in ours.population.values()]
    assert max(sizes) > 8  # hidden nodes were added: the structural paths ran too
    genes = [c for g in ours.population.values() for c in g.connections.values()]
    assert all(type(c) is ConnectionGene for c in genes)
