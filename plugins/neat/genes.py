"""neat-python's default genes with their per-gene work written out: the same draws, less Python.

Late in a run most of a generation's learner time is neat-python's reproduction, which
crosses and mutates every gene of every child through generic attribute objects (a method
call and several ``getattr`` per attribute). The genes here hold the same attributes as
``DefaultNodeGene`` / ``DefaultConnectionGene`` and compute their distance with the
library's own methods; only ``copy``, ``crossover`` and ``mutate`` are rewritten for the
attribute lists neat-python 2.0.0 defines, drawing from the global ``random`` in the
library's order with the library's float operations, so a run is bit for bit the same
(tests/test_neat_genes.py evolves both side by side). A rarely taken branch (a value
replaced by a fresh draw) calls the library's own attribute object.

:class:`Genome` is ``DefaultGenome`` with these gene types (neat-python's hook for gene
types is the genome's ``parse_config``).
"""
from __future__ import annotations

from random import choice, gauss, random

from neat.attributes import BoolAttribute, FloatAttribute, StringAttribute
from neat.genes import DefaultConnectionGene, DefaultNodeGene
from neat.genome import DefaultGenome

_new = object.__new__


def _attributes(gene_type) -> list[tuple[str, type]]:
    return [(a.name, type(a)) for a in gene_type._gene_attributes]


# The methods below are written for exactly these attribute lists; another neat-python
# would need them rewritten, so say so at import instead of evolving something else.
_NODE = [("bias", FloatAttribute), ("response", FloatAttribute), ("activation", StringAttribute),
         ("aggregation", StringAttribute), ("time_constant", FloatAttribute)]
_CONNECTION = [("weight", FloatAttribute), ("enabled", BoolAttribute)]
if _attributes(DefaultNodeGene) != _NODE or _attributes(DefaultConnectionGene) != _CONNECTION:
    raise ImportError("plugins.neat.genes is written for neat-python 2.0.0's gene attributes "
                      f"(nodes {_NODE}, connections {_CONNECTION}); this neat-python has "
                      f"{_attributes(DefaultNodeGene)} and {_attributes(DefaultConnectionGene)}")

_BY_NAME = {a.name: a for t in (DefaultNodeGene, DefaultConnectionGene) for a in t._gene_attributes}


def _float(name: str, value: float, config) -> float:
    """``FloatAttribute.mutate_value`` for attribute ``name``: one draw, then perturb or replace."""
    a = _BY_NAME[name]  # the library's attribute object names its config keys (mutate_rate_name, ...)
    rate = getattr(config, a.mutate_rate_name)
    r = random()
    if r < rate:
        value = value + gauss(0.0, getattr(config, a.mutate_power_name))
        return max(min(value, getattr(config, a.max_value_name)), getattr(config, a.min_value_name))
    if r < getattr(config, a.replace_rate_name) + rate:
        return a.init_value(config)
    return value


def _string(name: str, value: str, config) -> str:
    """``StringAttribute.mutate_value``: a draw only when the rate is positive."""
    a = _BY_NAME[name]
    rate = getattr(config, a.mutate_rate_name)
    if rate > 0 and random() < rate:
        return choice(getattr(config, a.options_name))
    return value


class NodeGene(DefaultNodeGene):
    """``DefaultNodeGene`` with its copy, crossover and mutation written out."""

    def copy(self):
        g = _new(type(self))
        g.key = self.key
        g.bias, g.response, g.activation = self.bias, self.response, self.activation
        g.aggregation, g.time_constant = self.aggregation, self.time_constant
        return g

    def crossover(self, other):
        # One draw per attribute in list order; above 0.5 takes this gene's value.
        g = _new(type(self))
        g.key = self.key
        g.bias = self.bias if random() > 0.5 else other.bias
        g.response = self.response if random() > 0.5 else other.response
        g.activation = self.activation if random() > 0.5 else other.activation
        g.aggregation = self.aggregation if random() > 0.5 else other.aggregation
        g.time_constant = self.time_constant if random() > 0.5 else other.time_constant
        return g

    def mutate(self, config):
        self.bias = _float("bias", self.bias, config)
        self.response = _float("response", self.response, config)
        self.activation = _string("activation", self.activation, config)
        self.aggregation = _string("aggregation", self.aggregation, config)
        self.time_constant = _float("time_constant", self.time_constant, config)


class ConnectionGene(DefaultConnectionGene):
    """``DefaultConnectionGene`` with its copy, crossover and mutation written out."""

    def copy(self):
        g = _new(type(self))
        g.key, g.innovation, g.weight, g.enabled = self.key, self.innovation, self.weight, self.enabled
        return g

    def crossover(self, other):
        g = _new(type(self))
        g.key, g.innovation = self.key, self.innovation
        g.weight = self.weight if random() > 0.5 else other.weight
        g.enabled = self.enabled if random() > 0.5 else other.enabled
        # NEAT's rule: a link disabled in either parent is disabled in the child 3 times in 4.
        if (not self.enabled or not other.enabled) and random() < 0.75:
            g.enabled = False
        return g

    def mutate(self, config):
        rate = config.weight_mutate_rate
        r = random()
        if r < rate:
            w = self.weight + gauss(0.0, config.weight_mutate_power)
            self.weight = max(min(w, config.weight_max_value), config.weight_min_value)
        elif r < config.weight_replace_rate + rate:
            self.weight = _BY_NAME["weight"].init_value(config)
        # BoolAttribute.mutate_value: the rate depends on the current value.
        if self.enabled:
            rate = config.enabled_mutate_rate + config.enabled_rate_to_false_add
        else:
            rate = config.enabled_mutate_rate + config.enabled_rate_to_true_add
        if rate > 0 and random() < rate:
            self.enabled = random() < 0.5


class Genome(DefaultGenome):
    """``DefaultGenome`` whose genes are :class:`NodeGene` and :class:`ConnectionGene`, and
    which carries ``development``: the genome's development genes, a list of
    ``config.development_genes`` values in [0, 1] (empty when the run evolves none).

    The development genes draw from the global ``random`` after the library's own draws of
    each operation, and only when the config has some: without them a run draws exactly what
    neat-python draws. New genome: each gene uniform in [0, 1]. Crossover: gene by gene from
    either parent, as a node gene's attributes (one draw each, above 0.5 the fitter parent's,
    neat-python's rule for which parent is the fitter). Mutation: each gene with probability
    ``development_mutate_rate`` perturbed by a Gaussian of std ``development_mutate_power``,
    then clipped to [0, 1]. They are no part of the compatibility distance: species are
    formed by the networks alone.
    """

    def __init__(self, key):
        super().__init__(key)
        self.development: list[float] = []

    @classmethod
    def parse_config(cls, param_dict):
        config = super().parse_config(param_dict)
        config.node_gene_type, config.connection_gene_type = NodeGene, ConnectionGene
        # Set by the learner (build_neat_config) when the run evolves development genes.
        config.development_genes = 0
        config.development_mutate_rate = 0.0
        config.development_mutate_power = 0.0
        return config

    def configure_new(self, config):
        super().configure_new(config)
        if config.development_genes:
            self.development = [random() for _ in range(config.development_genes)]

    def configure_crossover(self, genome1, genome2, config):
        super().configure_crossover(genome1, genome2, config)
        if config.development_genes:
            # The library's choice of the fitter parent (genome2 on a tie), whose gene a draw
            # above 0.5 takes, as for node and connection genes.
            fitter, other = (genome1, genome2) if genome1.fitness > genome2.fitness else (genome2, genome1)
            self.development = [a if random() > 0.5 else b for a, b in zip(fitter.development, other.development)]

    def mutate(self, config):
        super().mutate(config)
        if config.development_genes:
            rate, power = config.development_mutate_rate, config.development_mutate_power
            genes = self.development
            for i, v in enumerate(genes):
                if random() < rate:
                    genes[i] = max(min(v + gauss(0.0, power), 1.0), 0.0)
