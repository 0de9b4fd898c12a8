"""Parents derived from shared genes, for MultiNEAT, which records none.

MultiNEAT 0.12 gives every offspring a new genome id and keeps no note of the genomes it
came from (``Species::Reproduce``: a copy of the species' champion or of an elite, a mutated
copy of one parent, or a crossover of two, possibly mutated). What an offspring keeps of its
parents is their genes, value for value: a copy keeps every gene, a mutation changes few
(one kind of mutation per offspring), and crossover takes each matching gene whole from one
parent or the other. So each offspring's parents are derived from the generation it was bred
from (the generation before it, every genome of which may be a parent):

- its *mother* is the genome that holds the most of the offspring's genes exactly (same
  gene key, same values); on a tie, the one whose shared genes' values differ least from the
  offspring's, then the first in the population's order;
- its *father* is the genome, other than the mother, that holds the most of the offspring's
  genes the mother lacks, if it holds at least :data:`FATHER_GENES` of them: a crossover's
  genes from the other parent.

A gene is a link (key: its innovation; values: its weight) or a hidden or output neuron (key:
its id and activation function; values: a, b, bias, time constant); input and bias neurons are the same
in every genome and tell nothing. What this cannot tell apart is stated as such: two
identical genomes in the parents' generation (a champion and its copy) are the same mother
to it, and a gene made afresh by a mutation can match no parent. The genes an offspring has
from no genome of the generation before are those of its mutation.
"""
from __future__ import annotations

from operator import sub

import numpy as np

INPUT_TYPES = ("input", "bias")
#: The fewest of an offspring's genes the mother lacks that a father must hold: one gene in
#: common can be chance (a weight both inherited), a crossover passes on several.
FATHER_GENES = 2


def genes(data: dict) -> dict:
    """A genome's genes (:func:`~.network.genome_data`) as ``{key: values}``, keys told apart
    by kind (``("link", innovation)``, ``("neuron", id, activation)``), values numbers."""
    out = {("link", link["innovation"]): (link["weight"],) for link in data["links"]}
    for n in data["neurons"]:
        if n["type"] not in INPUT_TYPES:
            out[("neuron", n["id"], n["activation"])] = (n["a"], n["b"], n["bias"], n["time_constant"])
    return out


def derive(children: list[dict], pool: list[dict], pool_ids: list[int]) -> list[list[int]]:
    """Each of ``children``'s parents' ids (one or two) among ``pool`` (genomes as
    :func:`genes` gives them: gene key -> a tuple of numbers; ids ``pool_ids``); an empty list
    for a child that shares no gene with any genome of the pool."""
    column: dict = {}  # (key, values) -> column: each distinct gene of the pool
    for g in pool:
        for item in g.items():
            column.setdefault(item, len(column))
    held = np.zeros((len(pool), len(column) + 1), dtype=np.int32)  # held[j, c]: genome j holds gene c
    for j, g in enumerate(pool):
        held[j, [column[item] for item in g.items()]] = 1
    missing = len(column)  # the column of genes no genome of the pool holds (all zeros)
    out = []
    for child in children:
        cols = np.array([column.get(item, missing) for item in child.items()], dtype=np.intp)
        shared = held[:, cols].sum(axis=1) if len(pool) else np.zeros(0, dtype=np.int32)
        top = int(shared.max()) if len(pool) else 0
        if top == 0:
            out.append([])
            continue
        tied = np.flatnonzero(shared == top).tolist()
        mother = tied[0] if len(tied) == 1 else min(tied, key=lambda j: (_difference(child, pool[j]), j))
        rest = cols[held[mother, cols] == 0]  # the child's genes the mother lacks
        others = held[:, rest].sum(axis=1)
        others[mother] = 0
        best = int(others.max())
        if best >= FATHER_GENES:
            out.append([pool_ids[mother], pool_ids[int(np.flatnonzero(others == best)[0])]])
        else:
            out.append([pool_ids[mother]])
    return out


def _difference(child: dict, other: dict) -> tuple[int, float]:
    """How far ``other`` is from ``child`` over the child's genes: the genes it lacks, then the
    summed absolute difference of the values of those it has."""
    missing, total = 0, 0.0
    for key, values in child.items():
        theirs = other.get(key)
        if theirs is None:
            missing += 1
        else:
            total += sum(map(abs, map(sub, values, theirs)))
    return missing, total
