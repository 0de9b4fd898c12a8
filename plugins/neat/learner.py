"""``learner=neat``: NEAT from neat-python 2.0.0, driven one generation per ask/tell.

``tell`` runs the body of ``neat.Population.run`` for one generation, in the same order
(fitness, best, stagnation + reproduction, extinction, speciation), in the main process.
Two behaviours that neat-python lacks are added around it, each a config key: MultiNEAT's
dynamic compatibility threshold (``dynamic_compatibility``) and the periodic removal of the
worst old species (``kill_worst_species_each``, off by default: MultiNEAT 0.12 has the
parameters but never applies them). See docs/learners.md.

neat-python draws from Python's global ``random``. The learner keeps its own generator
state and swaps it in only while neat-python runs, so other code using ``random`` between
generations cannot change a run, and :meth:`state` can save it with the rest.
"""
from __future__ import annotations

import os
import random
import tempfile
from contextlib import contextmanager
from operator import attrgetter
from typing import Any, Iterator

import numpy as np

from morphdev.learner import Genes, Individuals, Learner

from .config import NeatConfig, neat_ini
from .network import CompiledNet, NeatCandidates, compile_genome, compile_links, usigmoid_activation
from .state import (
    gene_fields,
    genome_from_data,
    genome_from_rows,
    genome_to_data,
    genome_to_rows,
    peek_counter,
    random_state_from_data,
    random_state_to_data,
    set_counter,
    species_from_data,
    species_to_data,
)

STATE_FORMAT = "morphdev.neat/2"  # /2: genes as lists (genome_to_rows); /1 (a dict per gene) still loads
_FORMATS = {"morphdev.neat/1": genome_from_data, STATE_FORMAT: genome_from_rows}


def build_neat_config(cfg: NeatConfig, n_inputs: int, n_outputs: int, development_genes: int = 0):
    """A ``neat.Config`` generated from ``cfg`` (through a temporary INI file), with usigmoid;
    its genomes carry ``development_genes`` development genes (:class:`~.genes.Genome`)."""
    import neat

    from .genes import Genome
    from .speciation import SpeciesSet

    fd, path = tempfile.mkstemp(suffix=".ini", prefix="morphdev-neat-")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(neat_ini(cfg, n_inputs, n_outputs))
        config = neat.Config(Genome, neat.DefaultReproduction,
                             SpeciesSet, neat.DefaultStagnation, path)
    finally:
        os.unlink(path)
    config.genome_config.add_activation("usigmoid", usigmoid_activation)
    gc = config.genome_config
    gc.development_genes = int(development_genes)
    gc.development_mutate_rate = float(cfg.development_mutate_rate)
    gc.development_mutate_power = float(cfg.development_mutate_power)
    return config


_LINK = attrgetter("weight", "enabled")
_NODE = attrgetter("bias", "response", "activation", "aggregation")


def _compile(genome, input_keys, output_keys) -> CompiledNet:
    """Just what :func:`compile_links` reads, straight from the genome's genes."""
    conns, nodes = genome.connections, genome.nodes
    links = [(i, o, w, e) for (i, o), (w, e) in zip(conns, map(_LINK, conns.values()))]
    return compile_links(links, dict(zip(nodes, map(_NODE, nodes.values()))), input_keys, output_keys)


class NeatLearner(Learner):
    """NEAT (neat-python 2.0.0) with the authors' MultiNEAT parameters as defaults.

    Inputs are the episode's open-loop inputs (sine, bias), then with ``closed_loop`` the
    controlled joints' positions (:func:`morphdev.learner.input_size`); outputs pass the unsigned
    sigmoid, one per controlled joint. Candidates compute a whole population's outputs with
    numpy (flush, input, ``activations`` synchronous updates per control step).

    With ``development_genes=n`` every genome also carries n development genes in [0, 1]
    (:class:`~.genes.Genome`: drawn uniformly for a new genome, inherited gene by gene in
    crossover, mutated by ``development_mutate_rate`` and ``development_mutate_power``);
    candidates, :meth:`best` and the state carry them. With none (n = 0) the learner draws
    exactly what it drew before development genes existed.
    """

    #: Per-generation columns of history.csv (see :meth:`history_values`).
    history_columns = ("species", "compat_threshold", "species_removed")
    #: This learner evolves development genes (:class:`morphdev.learner.Learner`).
    development_genes = True
    #: neat-python records each offspring's parents (``DefaultReproduction.ancestors``).
    parents = "recorded"

    def __init__(self, config: NeatConfig, n_inputs: int, n_outputs: int, seed: int, development_genes: int = 0):
        super().__init__(config, n_inputs, n_outputs, seed)
        from neat.reporting import ReporterSet

        self.n_genes = int(development_genes)
        self.neat_config = build_neat_config(config, n_inputs, n_outputs, self.n_genes)
        nc = self.neat_config
        self.reporters = ReporterSet()  # neat-python's reporter hooks; empty by default
        self.stagnation = nc.stagnation_type(nc.stagnation_config, self.reporters)
        self.reproduction = nc.reproduction_type(nc.reproduction_config, self.reporters, self.stagnation)
        self.species = nc.species_set_type(nc.species_set_config, self.reporters)
        self.generation = 0
        self._best: dict | None = None
        self._asked: list[int] | None = None
        self._columns: dict | None = None
        self._nets: dict[int, CompiledNet] = {}  # genome key -> its compiled net (current population)
        # genome key -> its parents' keys, for the current population (an elite keeps its own)
        self._parents: dict[int, tuple] = {}
        self._told: tuple | None = None  # the generation just told: (keys, genomes, species, parents)
        # The same state as ``random.seed(seed)`` (what ``neat.Population(seed=...)`` does).
        self._random_state = random.Random(seed).getstate()
        with self._neat_random():
            self.population = self._create_population()
            self.species.speciate(nc, self.population, self.generation)
        self._record_parents()

    # ------------------------------------------------------------------ the loop
    def ask(self) -> NeatCandidates:
        """The current population, compiled to arrays, in population order."""
        self._asked = list(self.population)
        nc = self.neat_config.genome_config
        # A genome's genes never change once it is in a population (reproduction makes new
        # children; elites are carried over as they are), so a survivor's net is reused.
        known = self._nets
        nets = {k: known.get(k) or _compile(self.population[k], nc.input_keys, nc.output_keys)
                for k in self._asked}
        self._nets = nets
        genes = (np.array([self.population[k].development for k in self._asked], dtype=float).reshape(-1, self.n_genes)
                 if self.n_genes else None)
        return NeatCandidates(list(nets.values()), self.n_inputs, self.n_outputs, self.config.activations,
                              open_loop=not self.config.closed_loop, genes=genes)

    def tell(self, fitness: np.ndarray) -> None:
        """One generation of neat-python's loop with the fitness of the last ``ask``."""
        fitness = np.asarray(fitness, dtype=float).ravel()
        keys = self._asked if self._asked is not None else list(self.population)
        if fitness.shape[0] != len(keys):
            raise ValueError(f"got {fitness.shape[0]} fitness values for {len(keys)} candidates")
        if not np.all(np.isfinite(fitness)):
            raise ValueError("fitness values must be finite (the core maps blow-ups to a finite worst)")
        for k, f in zip(keys, fitness):
            self.population[k].fitness = float(f)
        self._asked = None
        nc = self.neat_config
        # What individuals() reports of the population just told; its genomes are never
        # changed by reproduction (children are new genomes, elites are carried as they are).
        self._told = (keys, [self.population[k] for k in keys], dict(self.species.genome_to_species),
                      self._parents)
        # Species and threshold of the population just told; speciation below makes the next ones.
        before = set(self.species.species)
        threshold = float(nc.species_set_config.compatibility_threshold)
        with self._neat_random():
            best = None
            for g in self.population.values():
                if best is None or g.fitness > best.fitness:
                    best = g
            self.reporters.post_evaluate(nc, self.population, self.species, best)
            if self._best is None or best.fitness > self._best["fitness"]:
                self._best = self._best_data(best)
            n_species = len(self.species.species)
            self._kill_worst_species(best)
            self.population = self.reproduction.reproduce(nc, self.species, nc.pop_size, self.generation)
            if not self.species.species:
                self.reporters.complete_extinction()
                if not nc.reset_on_extinction:
                    raise RuntimeError("neat: every species went extinct (learner.reset_on_extinction=false)")
                self.population = self._create_population()
            self._record_parents()
            self._adapt_compatibility(n_species)
            self.species.speciate(nc, self.population, self.generation)
            self.reporters.end_generation(nc, self.population, self.species)
        self._columns = {"species": len(before), "compat_threshold": threshold,
                         "species_removed": len(before - set(self.species.species))}
        self.generation += 1

    def _record_parents(self) -> None:
        """Each genome of the new population's parents, from neat-python's log of the
        offspring it just made (``ancestors``: two keys, the same key twice for a clone of one
        parent, none for a new genome); an elite, which is not in the log, keeps its own.

        neat-python never reads the log itself and it grows without bound over a run, so it
        is emptied here: it holds exactly this generation's offspring."""
        log = self.reproduction.ancestors
        old = self._parents
        self._parents = {k: tuple(dict.fromkeys(log[k])) if k in log else old.get(k) for k in self.population}
        log.clear()

    def individuals(self) -> Individuals:
        """The population just told, in ``ask`` order: genome keys, their parents (recorded by
        neat-python), species, and each genome's node and connection genes (``nodes``:
        key and :func:`~.state.gene_fields`; ``links``: source, target, innovation, then
        weight and enabled), with ``development_genes`` when the run evolves some."""
        if self._told is None:
            raise RuntimeError("individuals() before the first tell()")
        keys, genomes, species, parents = self._told
        gc = self.neat_config.genome_config
        node_fields = ("key", *gene_fields(gc.node_gene_type))
        link_fields = ("source", "target", "innovation", *gene_fields(gc.connection_gene_type))
        with_development = bool(self.n_genes)

        def genome() -> dict:  # in the writer thread: these genomes are never changed again
            rows = [genome_to_rows(g) for g in genomes]
            out = {"nodes": Genes(node_fields, [r["nodes"] for r in rows]),
                   "links": Genes(link_fields, [r["connections"] for r in rows])}
            if with_development:
                out["development_genes"] = [r["development"] for r in rows]
            return out

        return Individuals(ids=list(keys), parents=[None if parents.get(k) is None else list(parents[k]) for k in keys],
                           species=[species.get(k) for k in keys], genome=genome)

    def history_values(self) -> dict:
        """The generation just told: its number of species, the compatibility threshold its
        genomes were divided into species with, and how many of those species are gone from
        the next population (stagnation, ``kill_worst_species_each``, no member left)."""
        if self._columns is None:
            raise RuntimeError("history_values() before the first tell()")
        return dict(self._columns)

    def _create_population(self) -> dict:
        gc = self.neat_config.genome_config
        # neat-python's "full" start adds a self-loop on every node of a recurrent genome;
        # MultiNEAT's seed genome has only input->output links, so build it feed-forward.
        recurrent = not gc.feed_forward
        gc.feed_forward = True
        try:
            return self.reproduction.create_new(self.neat_config.genome_type, gc, self.neat_config.pop_size)
        finally:
            gc.feed_forward = not recurrent

    def _adapt_compatibility(self, n_species: int) -> None:
        """MultiNEAT's DynamicCompatibility: steer the species count into [min, max]."""
        cfg = self.config
        if not cfg.dynamic_compatibility:
            return
        ssc = self.neat_config.species_set_config
        if n_species > cfg.max_species:
            ssc.compatibility_threshold += cfg.compatibility_modifier
        elif n_species < cfg.min_species:
            ssc.compatibility_threshold -= cfg.compatibility_modifier
        ssc.compatibility_threshold = max(ssc.compatibility_threshold, cfg.min_compatibility_threshold)

    def _kill_worst_species(self, best) -> None:
        """Drop the worst old species every ``kill_worst_species_each`` generations.

        What MultiNEAT's KillWorstSpeciesEach/KillWorstAge describe; MultiNEAT 0.12 itself
        never applies them, hence off by default.
        """
        each = self.config.kill_worst_species_each
        if each <= 0 or self.generation == 0 or self.generation % each != 0:
            return
        species = self.species.species
        if len(species) < 2:
            return
        old = [s for sid, s in sorted(species.items())
               if self.generation - s.created >= self.config.kill_worst_age and best.key not in s.members]
        if not old:
            return
        worst = min(old, key=lambda s: (max(m.fitness for m in s.members.values()), s.key))
        del species[worst.key]

    @contextmanager
    def _neat_random(self) -> Iterator[None]:
        outside = random.getstate()
        random.setstate(self._random_state)
        try:
            yield
        finally:
            self._random_state = random.getstate()
            random.setstate(outside)

    # ------------------------------------------------------------------ results
    def _best_data(self, genome) -> dict:
        gc = self.neat_config.genome_config
        data = genome_to_data(genome, enabled_only=True)
        for c in data["connections"]:
            del c["enabled"]
        best = {
            "format": "neat-python genome",
            "library": "neat-python",
            "library_version": self.library_version(),
            "fitness": float(genome.fitness),
            "key": genome.key,
            "generation": self.generation,
            "input_keys": list(gc.input_keys),
            "output_keys": list(gc.output_keys),
            "activations": self.config.activations,
            "closed_loop": bool(self.config.closed_loop),
            "nodes": data["nodes"],
            "connections": data["connections"],
        }
        if self.n_genes:
            best["development_genes"] = [float(v) for v in genome.development]
        return best

    def best(self) -> dict:
        """The best genome ever evaluated, as plain data (nodes, enabled links, fitness)."""
        if self._best is None:
            raise RuntimeError("no generation has been told yet")
        return self._best

    @classmethod
    def controller_from(cls, data: dict) -> NeatCandidates:
        """A one-genome :class:`NeatCandidates` from :meth:`best`'s data (no learner needed);
        with its development genes (``development_genes``) if it has some."""
        net = compile_genome(data, data["input_keys"], data["output_keys"])
        genes = data.get("development_genes")
        return NeatCandidates([net], len(data["input_keys"]), len(data["output_keys"]), int(data.get("activations", 2)),
                              open_loop=not data.get("closed_loop", False),
                              genes=None if genes is None else np.array([genes], dtype=float))

    @staticmethod
    def library_version() -> str:
        import neat

        return neat.__version__

    # ------------------------------------------------------------------ resume
    def state(self) -> dict:
        """Everything needed to continue bit-identically, as JSON-compatible data.

        Not kept: neat-python's ``reproduction.ancestors`` (a parent log evolution never reads).
        """
        gc = self.neat_config.genome_config
        tracker = self.reproduction.innovation_tracker
        state = {
            "format": STATE_FORMAT,
            "library_version": self.library_version(),
            "n_inputs": self.n_inputs,
            "n_outputs": self.n_outputs,
            "generation": self.generation,
            "gene_fields": self._gene_fields(),
            "population": [genome_to_rows(g) for g in self.population.values()],
            "species": species_to_data(self.species, self.population, genome_to_rows),
            "next_genome_key": peek_counter(self.reproduction, "genome_indexer"),
            "next_node_key": peek_counter(gc, "node_indexer"),
            "innovation": {
                "global_counter": tracker.global_counter,
                "generation_innovations": [[i, o, t, n] for (i, o, t), n in tracker.generation_innovations.items()],
            },
            "compatibility_threshold": self.neat_config.species_set_config.compatibility_threshold,
            "best": self._best,
            "asked": self._asked,
            "random": random_state_to_data(self._random_state),
            # individuals.parquet's parents of the population (a state written before had none)
            "parents": [[k, None if p is None else list(p)] for k, p in self._parents.items()],
        }
        if self.n_genes:  # each genome's own are with it (genome_to_rows: "development")
            state["development_genes"] = self.n_genes
        return state

    def _gene_fields(self) -> dict:
        """What each gene row of the state holds (genome_to_rows), for a reader and the loader."""
        gc = self.neat_config.genome_config
        return {"nodes": ["key", *gene_fields(gc.node_gene_type)],
                "connections": ["in", "out", "innovation", *gene_fields(gc.connection_gene_type)]}

    def load_state(self, state: dict) -> None:
        """Restore :meth:`state`'s data (e.g. after ``json.loads``)."""
        genome_from = _FORMATS.get(state.get("format"))
        if genome_from is None:
            raise ValueError(f"not a neat learner state (format {state.get('format')!r}, expected {STATE_FORMAT!r})")
        if genome_from is genome_from_rows and state["gene_fields"] != self._gene_fields():
            raise ValueError(f"state's genes hold {state['gene_fields']}, this learner's {self._gene_fields()}")
        if (state["n_inputs"], state["n_outputs"]) != (self.n_inputs, self.n_outputs):
            raise ValueError(
                f"state is for {state['n_inputs']} inputs/{state['n_outputs']} outputs, "
                f"this learner has {self.n_inputs}/{self.n_outputs}"
            )
        if state.get("development_genes", 0) != self.n_genes:
            raise ValueError(f"state is for {state.get('development_genes', 0)} development genes per genome, "
                             f"this learner has {self.n_genes}")
        gc = self.neat_config.genome_config
        self.generation = int(state["generation"])
        self.population = {d["key"]: genome_from(d, gc) for d in state["population"]}
        self._nets = {}
        species_from_data(state["species"], self.species, self.population, gc, genome_from)
        set_counter(self.reproduction, "genome_indexer", state["next_genome_key"])
        set_counter(gc, "node_indexer", state["next_node_key"])
        tracker = self.reproduction.innovation_tracker
        tracker.global_counter = int(state["innovation"]["global_counter"])
        tracker.generation_innovations = {(i, o, t): n for i, o, t, n in state["innovation"]["generation_innovations"]}
        gc.innovation_tracker = tracker
        self.reproduction.ancestors = {}
        self._parents = {k: None if p is None else tuple(p) for k, p in state.get("parents", [])}
        self._told = None
        self.neat_config.species_set_config.compatibility_threshold = float(state["compatibility_threshold"])
        self._best = state["best"]
        self._asked = state["asked"]
        self._random_state = random_state_from_data(state["random"])
