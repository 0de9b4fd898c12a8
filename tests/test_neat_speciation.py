"""The NEAT learner's speciation against neat-python's own, bit for bit.

The learner swaps in :class:`SpeciesSet` (one representative's distances to all genomes at
a time, as arrays) for speed; it must leave every run exactly as neat-python's
``DefaultSpeciesSet`` would.
"""
from __future__ import annotations

import copy

import pytest

neat = pytest.importorskip("neat")

from morphdev_plugins.neat.speciation import SpeciesSet  # noqa: E402
from tests.test_neat import INPUTS, make, toy_fitness  # noqa: E402


@pytest.fixture(scope="module")
def evolved():
    learner = make(population=30, seed=6)
    for _ in range(12):
        learner.tell(toy_fitness(learner.ask().outputs(INPUTS)))
    return learner


def _partition(species_set) -> dict:
    return {
        "genome_to_species": dict(species_set.genome_to_species),
        "species": {sid: (s.representative.key, list(s.members), s.created)
                    for sid, s in species_set.species.items()},
        "next": next(copy.deepcopy(species_set.indexer)),
    }


class _Compare:
    """Runs neat-python's speciate on a copy before the learner's own, and compares."""

    def __init__(self, learner):
        self.species_set, self.checked, self.created = learner.species, 0, 0
        self.inner = learner.species.speciate
        learner.species.speciate = self

    def __call__(self, config, population, generation):
        library = copy.deepcopy(self.species_set)
        self.species_set.indexer = copy.deepcopy(library.indexer)  # its __getstate__ took a value
        library.__class__ = neat.DefaultSpeciesSet
        before = next(copy.deepcopy(self.species_set.indexer))
        neat.DefaultSpeciesSet.speciate(library, config, population, generation)
        self.inner(config, population, generation)
        assert _partition(self.species_set) == _partition(library)
        self.checked += 1
        self.created += next(copy.deepcopy(self.species_set.indexer)) - before


@pytest.mark.parametrize("threshold, dynamic", [(2.0, True), (1.5, False), (3.0, False)])
def test_speciation_is_neat_pythons(threshold, dynamic):
    """Along an evolving run (hidden nodes, recurrent links, disjoint genes), the species,
    their representatives and members are the library's after every generation; a low
    threshold makes many small species, a high one a few large ones."""
    learner = make(population=40, seed=3, compatibility_threshold=threshold, dynamic_compatibility=dynamic)
    assert type(learner.species) is SpeciesSet
    compare = _Compare(learner)
    for _ in range(15):
        learner.tell(toy_fitness(learner.ask().outputs(INPUTS)))
    assert compare.checked == 15
    sizes = [len(s.members) for s in learner.species.species.values()]
    assert compare.created > 0  # species were made in the second phase too
    assert max(sizes) > 1


def test_the_distances_are_the_genomes_own(evolved):
    """The batched distances equal DefaultGenome.distance for every pair, with
    the representative as ``self``: summed in the representative's gene order."""
    from morphdev_plugins.neat.speciation import _Table

    gc = evolved.neat_config.genome_config
    genomes = list(evolved.population.values())
    table = _Table(genomes, gc)
    for rep in genomes:
        got = table.distances(rep, genomes).tolist()
        assert got == [neat.DefaultGenome.distance(rep, g, gc) for g in genomes]


def test_non_finite_genes_fall_back_to_the_library(evolved, monkeypatch):
    learner = copy.deepcopy(evolved)
    g = next(iter(learner.population.values()))
    next(iter(g.connections.values())).weight = float("nan")
    called = []
    real = neat.DefaultSpeciesSet.speciate
    monkeypatch.setattr(neat.DefaultSpeciesSet, "speciate",
                        lambda self, *a: (called.append(1), real(self, *a))[1])
    learner.species.speciate(learner.neat_config, learner.population, learner.generation)
    assert called == [1]
