"""neat-python's speciation with each representative's distances computed as one array operation.

``DefaultSpeciesSet.speciate`` asks for one distance at a time, always the representative's
``distance`` to a genome (first the old representatives against the new population, then
each new representative against the genomes after it). :class:`SpeciesSet` asks the same
questions in batches: one representative against every genome still to be placed. The
distances are bit for bit those of ``DefaultGenome.distance``: the homologous gene terms are
the same float operations, summed left to right in the representative's gene order (a
cumulative sum, where a gene the other genome lacks adds exactly 0.0), and a pair the
library would have found in its distance cache the other way round is taken from the cache
here too. Species, representatives and members come out as the library's; the tests compare
both on evolved populations.

For gene types whose distance is not neat-python's default one, non-finite gene values, or
a population smaller than the species set, the library's own method runs.
"""
from __future__ import annotations

import math
from operator import attrgetter
from statistics import mean, stdev

import numpy as np
from neat.genes import DefaultConnectionGene, DefaultNodeGene
from neat.species import DefaultSpeciesSet, Species


class _Part:
    """One kind of gene (nodes or connections) of a set of genomes, as dense arrays.

    Row ``i`` is genome ``i``; a column is one gene key of any of them. ``cols[i]`` lists
    genome ``i``'s columns in its dict order (the order the library sums in).
    """

    def __init__(self, gene_dicts: list[dict], fields: tuple, codes: tuple):
        self.columns: dict = {}
        for genes in gene_dicts:
            for k in genes:
                self.columns.setdefault(k, len(self.columns))
        shape = (len(gene_dicts), len(self.columns))
        sizes = [len(g) for g in gene_dicts]
        self.size = np.array(sizes, dtype=np.int64)
        # Every gene of every genome at once: its row, its column, its values (read in C).
        flat = [g for genes in gene_dicts for g in genes.values()]
        rows = np.repeat(np.arange(len(gene_dicts), dtype=np.intp), sizes)
        columns = self.columns
        cols = np.fromiter((columns[k] for genes in gene_dicts for k in genes), dtype=np.intp, count=len(flat))
        self.cols = np.split(cols, np.cumsum(sizes)[:-1]) if gene_dicts else []
        self.present = np.zeros(shape, dtype=bool)
        self.present[rows, cols] = True
        self.floats = []
        for f in fields:
            arr = np.zeros(shape)
            arr[rows, cols] = np.fromiter(map(attrgetter(f), flat), dtype=float, count=len(flat))
            self.floats.append(arr)
        self.codes = []
        for c in codes:  # equal values, equal codes (names or flags)
            table: dict = {}
            arr = np.zeros(shape, dtype=np.int64)
            arr[rows, cols] = [table.setdefault(v, len(table)) for v in map(attrgetter(c), flat)]
            self.codes.append(arr)
        self.finite = all(np.isfinite(a).all() for a in self.floats)

    def distance(self, r: int, rows: np.ndarray, weight: float, disjoint_coefficient: float) -> np.ndarray:
        """Genome ``r``'s part of ``DefaultGenome.distance`` to each genome of ``rows``."""
        cols = self.cols[r]
        size = self.size[rows]
        common = np.zeros(len(rows), dtype=np.int64)
        total = np.zeros(len(rows))
        if len(cols):
            ix = np.ix_(rows, cols)
            present = self.present[ix]
            terms = None
            for arr in self.floats:  # abs(a.x - b.x) + abs(a.y - b.y) + ..., left to right
                term = np.abs(arr[r, cols] - arr[ix])
                terms = term if terms is None else terms + term
            for arr in self.codes:  # d += 1.0 where the names differ (+ 0.0 elsewhere: exact)
                terms = terms + (arr[r, cols] != arr[ix])
            terms = terms * weight
            terms[~present] = 0.0
            total = np.cumsum(terms, axis=1)[:, -1]
            common = present.sum(axis=1)
        disjoint = (size - common) + (len(cols) - common)
        largest = np.maximum(size, len(cols))
        out = np.zeros(len(rows))
        some = largest > 0  # the library skips a part that neither genome has
        out[some] = (total[some] + disjoint_coefficient * disjoint[some]) / largest[some]
        return out


class _Table:
    """The genomes of one speciation (new population and old representatives) as arrays."""

    def __init__(self, genomes: list, genome_config):
        self.row = {id(g): i for i, g in enumerate(genomes)}
        self.nodes = _Part([g.nodes for g in genomes], ("bias", "response", "time_constant"),
                           ("activation", "aggregation"))
        self.connections = _Part([g.connections for g in genomes], ("weight",), ("enabled",))
        self.weight = genome_config.compatibility_weight_coefficient
        self.disjoint = genome_config.compatibility_disjoint_coefficient
        self.finite = self.nodes.finite and self.connections.finite

    def distances(self, rep, genomes: list) -> np.ndarray:
        """``rep.distance(g)`` for each of ``genomes``."""
        r = self.row[id(rep)]
        rows = np.fromiter((self.row[id(g)] for g in genomes), dtype=np.intp, count=len(genomes))
        return (self.nodes.distance(r, rows, self.weight, self.disjoint)
                + self.connections.distance(r, rows, self.weight, self.disjoint))


class SpeciesSet(DefaultSpeciesSet):
    """``DefaultSpeciesSet`` whose :meth:`speciate` computes distances in batches."""

    def speciate(self, config, population, generation):
        gc = config.genome_config
        old = [(sid, self.species[sid].representative) for sid in sorted(self.species)]
        if (gc.node_gene_type.distance is not DefaultNodeGene.distance
                or gc.connection_gene_type.distance is not DefaultConnectionGene.distance
                or len(old) > len(population)):
            return super().speciate(config, population, generation)
        genomes = list(population.values())
        known = {id(g) for g in genomes}
        table = _Table(genomes + [rep for _, rep in old if id(rep) not in known], gc)
        if not table.finite:
            return super().speciate(config, population, generation)
        threshold = self.species_set_config.compatibility_threshold
        cache: dict = {}  # (key, key) -> distance, both ways, as the library's GenomeDistanceCache

        def batch(rep, gids: list) -> list[float]:
            computed = table.distances(rep, [population[g] for g in gids])
            out = []
            for gid, d in zip(gids, computed.tolist()):
                pair = (rep.key, gid)
                if pair in cache:
                    d = cache[pair]
                else:
                    cache[pair] = cache[gid, rep.key] = d
                out.append(d)
            return out

        unspeciated = sorted(population)
        new_representatives: dict = {}
        new_members: dict = {}
        for sid, rep in old:
            d = batch(rep, unspeciated)
            new_rid = unspeciated[int(np.argmin(d))]  # the first closest, as min() over the candidates
            new_representatives[sid] = new_rid
            new_members[sid] = [new_rid]
            unspeciated.remove(new_rid)

        # Each representative's distances to the genomes after it, asked when it becomes one.
        to_rep: dict = {}
        for sid, rid in new_representatives.items():
            to_rep[sid] = dict(zip(unspeciated, batch(population[rid], unspeciated)))
        while unspeciated:
            gid = unspeciated.pop(0)
            best_sid, best_d = None, math.inf
            for sid in new_representatives:
                d = to_rep[sid][gid]
                if d < threshold and d < best_d:
                    best_sid, best_d = sid, d
            if best_sid is not None:
                new_members[best_sid].append(gid)
            else:
                sid = next(self.indexer)
                new_representatives[sid] = gid
                new_members[sid] = [gid]
                to_rep[sid] = dict(zip(unspeciated, batch(population[gid], unspeciated)))

        self.genome_to_species = {}
        for sid in sorted(new_representatives):
            s = self.species.get(sid)
            if s is None:
                s = self.species[sid] = Species(sid, generation)
            for gid in new_members[sid]:
                self.genome_to_species[gid] = sid
            s.update(population[new_representatives[sid]], {gid: population[gid] for gid in new_members[sid]})

        if self.reporters.reporters and len(population) > 1:  # only a report reads these
            self.reporters.info(f"Mean genetic distance {mean(cache.values()):.3f}, "
                                f"standard deviation {stdev(cache.values()):.3f}")
