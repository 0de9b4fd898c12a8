"""``learner=multineat``: the paper's learner, MultiNEAT 0.12, driven by ask/tell.

One ``Population.Epoch()`` per ``tell``. Candidates are the population's genomes in
MultiNEAT's own order (species by species), each compiled once to numpy arrays
(:mod:`.network`). MultiNEAT is imported when a learner is built, so the plugin registers
(and the rest of morphdev runs) without it.

Resume: MultiNEAT 0.12 cannot save its random generator, and ``Population.Save`` plus
``Population(filename)`` lose the species (membership, ages, stagnation counters, best
fitness), the generation counter, the best genome ever, the dynamic compatibility threshold's
history and the phased-search counters. So :meth:`MultineatLearner.state` stores what decides
the run instead, the seed and every fitness vector told so far, and
:meth:`MultineatLearner.load_state` replays them through a fresh population (MultiNEAT is
deterministic for a seed and a fitness sequence); a digest of the population's genomes
checks that the replay arrived at the saved population.

Development genes (``development_genes=n``, e.g. ``development=evolved``) are MultiNEAT genome
traits (``Parameters.SetGenomeTraitParameters``): n float traits in [0, 1] that MultiNEAT
itself draws for the first population (uniform), inherits in its crossover and mutates, with
the population's own generator, so the replay reproduces them too; as ``Genome.Serialize``
leaves trait values out, the digest adds them (only then: a run without development genes
has the digest it had before). See docs/learners.md.
"""
from __future__ import annotations

import hashlib
from operator import itemgetter
from typing import Any

import numpy as np

from morphdev.config import ConfigError
from morphdev.learner import Candidates, Genes, Individuals, Learner

from .authors import AUTHORS_PARAMETERS
from .config import PARAMETERS
from .network import CompiledNetwork, genome_data
from .parents import derive, genes as gene_values

STATE_FORMAT = "morphdev.multineat/1"
#: The MultiNEAT genome trait of development gene i.
TRAIT = "development_{:03d}"


def import_multineat():
    """The MultiNEAT module (``multineat`` on PyPI 0.12; ``MultiNEAT`` in older builds)."""
    try:
        import multineat as neat
    except ImportError:
        try:
            import MultiNEAT as neat  # type: ignore[no-redef]
        except ImportError as err:
            raise ImportError(
                "learner=multineat needs MultiNEAT: pip install 'morphdev[multineat]' (multineat==0.12)"
            ) from err
    return neat


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    for dist in ("multineat", "MultiNEAT"):
        try:
            return version(dist)
        except PackageNotFoundError:
            continue
    return "unknown"


class GenomeCandidates(Candidates):
    """A generation's networks, as plain-data genomes compiled to numpy (or MultiNEAT nets);
    ``genes``: their development genes [P, n], or None."""

    def __init__(self, genomes: list[dict], activations: int, native: list[Any] | None = None,
                 open_loop: bool = True, genes: np.ndarray | None = None):
        self.open_loop = open_loop
        self.genes = genes
        self.genomes = genomes
        self.activations = activations
        self.networks = [CompiledNetwork(g) for g in genomes]
        self.native = native  # MultiNEAT genomes, for network=multineat

    @property
    def size(self) -> int:
        return len(self.genomes)

    def outputs(self, inputs: np.ndarray) -> np.ndarray:
        if self.native is not None:
            return np.stack([multineat_outputs(g, inputs, self.activations) for g in self.native])
        return np.stack([net.outputs(inputs, self.activations) for net in self.networks])

    def policy(self, index: int):
        """Network ``index`` on one input vector (all of it: a vector of another length than
        the network's inputs raises ValueError) -> outputs [A] in [0, 1]."""
        net = self.networks[index]

        def act(x: np.ndarray) -> np.ndarray:
            x = np.asarray(x, dtype=float).reshape(-1)
            if x.shape[0] != net.n_inputs:
                raise ValueError(f"multineat policy: {x.shape[0]} inputs for a network with {net.n_inputs} "
                                 "(the learner's n_inputs must be morphdev.learner.input_size)")
            return net.outputs(x[None, :], self.activations)[0]

        return act


def multineat_outputs(genome: Any, inputs: np.ndarray, activations: int = 2) -> np.ndarray:
    """MultiNEAT's own activation, as the authors ran it: per control step Flush, Input, Activate x n."""
    neat = import_multineat()
    net = neat.NeuralNetwork()
    genome.BuildPhenotype(net)
    rows = []
    for x in np.asarray(inputs, dtype=float):
        net.Flush()
        net.Input([float(v) for v in x])
        for _ in range(activations):
            net.Activate()
        rows.append(list(net.Output()))
    return np.array(rows, dtype=float)


class MultineatLearner(Learner):
    """MultiNEAT 0.12 with the authors' parameters (see :class:`~.config.MultineatConfig`).

    The genome starts minimal: ``n_inputs`` inputs (the last one is MultiNEAT's bias
    neuron, fed the constant bias input 1.0; with ``closed_loop`` the inputs are the open-loop
    pair, then the controlled joints' positions, and MultiNEAT's bias neuron is fed the last
    of these, an input like the others to the network's activation), no hidden neurons, ``n_outputs`` unsigned
    sigmoid outputs, weights uniform in [-weight_range, weight_range]; the Population's RNG
    is seeded with the run's seed.

    With ``development_genes=n`` every genome carries n development genes in [0, 1], MultiNEAT
    genome traits (:data:`TRAIT` names them): see the module docstring.
    """

    #: Per-generation columns of history.csv (see :meth:`history_values`).
    history_columns = ("species", "compat_threshold", "species_removed")
    #: This learner evolves development genes (:class:`morphdev.learner.Learner`).
    development_genes = True
    #: MultiNEAT records no parents: they are derived from shared genes (:mod:`.parents`).
    parents = "derived"

    def __init__(self, config: Any, n_inputs: int, n_outputs: int, seed: int, development_genes: int = 0):
        super().__init__(config, n_inputs, n_outputs, seed)
        self.neat = import_multineat()
        self.n_genes = int(development_genes)
        # MultiNEAT keeps traits in a std::map, visited in name order: zero-padded, that is gene order.
        self.traits = [TRAIT.format(i) for i in range(self.n_genes)]
        self.learner_seed = int(config.seed if config.seed is not None else seed)
        self.parameters = self._parameters()
        self.population = self._new_population()
        self.generation = 0
        self.told: list[list[float]] = []
        self._asked: list[Any] | None = None
        self._asked_data: list[dict] | None = None  # the asked genomes as plain data
        self._best: dict | None = None
        self._columns: dict | None = None
        # individuals(): the generation just told (ids, species, genomes, development genes)
        # and the one before it, whose genomes are its possible parents
        self._told: dict | None = None
        self._pool: dict | None = None

    def _parameters(self):
        """MultiNEAT.Parameters: the authors' table, then the named keys, then ``params``."""
        p = self.neat.Parameters()
        for field, value in AUTHORS_PARAMETERS.items():
            setattr(p, field, value)
        for key, field in PARAMETERS.items():
            setattr(p, field, getattr(self.config, key))
        for field, value in self.config.params.items():
            if not hasattr(p, field):
                raise ConfigError(f"learner.params.{field}: not a MultiNEAT.Parameters field")
            setattr(p, field, value)
        for name in self.traits:
            p.SetGenomeTraitParameters(name, self._trait())
        return p

    def _trait(self) -> dict:
        """A development gene as a MultiNEAT genome trait: a float in [0, 1], mutated with
        probability ``development_mutation_rate`` by a uniform step of at most
        ``development_mutation_max_power`` (clamped; never replaced by a fresh draw), and no part
        of the compatibility distance (species are formed by the networks alone)."""
        return {"type": "float", "importance_coeff": 0.0,
                "mutation_prob": float(self.config.development_mutation_rate),
                "details": {"min": 0.0, "max": 1.0, "mut_power": float(self.config.development_mutation_max_power),
                            "mut_replace_prob": 0.0}}

    def _genes(self, genome) -> list[float]:
        """A genome's development genes, in gene order."""
        traits = genome.GetGenomeTraits()
        return [float(traits[name]) for name in self.traits]

    def _new_population(self):
        neat = self.neat
        sig = neat.ActivationFunction.UNSIGNED_SIGMOID
        genome = neat.Genome(0, self.n_inputs, 0, self.n_outputs, False, sig, sig, 0, self.parameters, 0)
        return neat.Population(genome, self.parameters, True, float(self.config.weight_range), self.learner_seed)

    def _genomes(self) -> list[Any]:
        return [g for s in self.population.Species for g in s.Individuals]

    def ask(self) -> GenomeCandidates:
        if self._asked is None:
            self._asked = self._genomes()
        # copies: the population's own genomes are freed by the next Epoch()
        native = [self.neat.Genome(g) for g in self._asked] if self.config.network == "multineat" else None
        genes = (np.array([self._genes(g) for g in self._asked], dtype=float).reshape(-1, self.n_genes)
                 if self.n_genes else None)
        self._asked_data = [genome_data(g) for g in self._asked]
        return GenomeCandidates(self._asked_data, int(self.config.activations), native,
                                open_loop=not self.config.closed_loop, genes=genes)

    def tell(self, fitness: np.ndarray) -> None:
        if self._asked is None:
            raise RuntimeError("tell() before ask()")
        fit = [float(f) for f in np.asarray(fitness, dtype=float).reshape(-1)]
        if len(fit) != len(self._asked):
            raise ValueError(f"{len(fit)} fitness values for {len(self._asked)} genomes")
        self._tell(fit)

    def _tell(self, fit: list[float], record: bool = True) -> None:
        genomes = self._asked if self._asked is not None else self._genomes()
        if record:  # what individuals() reports; read before Epoch frees the genomes
            self._record(genomes)
        offset = float(self.config.fitness_offset)
        best = int(np.argmax(np.where(np.isfinite(fit), fit, -np.inf)))
        if np.isfinite(fit[best]) and (self._best is None or fit[best] > self._best["fitness"]):
            self._best = {"fitness": fit[best], "genome": genome_data(genomes[best]),
                          "multineat": genomes[best].Serialize(), "generation": self.generation}
            if self.n_genes:
                self._best["development_genes"] = self._genes(genomes[best])
        for g, f in zip(genomes, fit):
            g.SetFitness(f + offset)
            g.SetEvaluated()
        self._asked = self._asked_data = None  # Epoch replaces the genomes: the references are stale after it
        # Species and threshold of the population just told; Epoch moves the threshold for the next.
        before = {s.ID() for s in self.population.Species}
        threshold = float(self.population.Parameters.CompatTreshold)
        self.population.Epoch()
        after = {s.ID() for s in self.population.Species}
        self._columns = {"species": len(before), "compat_threshold": threshold,
                         "species_removed": len(before - after)}
        self.told.append(fit)
        self.generation += 1

    def _record(self, genomes: list[Any]) -> None:
        """Keep the generation being told for :meth:`individuals` (plain data only), and the
        one before it as its possible parents."""
        data = self._asked_data if self._asked_data is not None else [genome_data(g) for g in genomes]
        # a genome's species: the population's species in order, each's members in order (_genomes)
        species = [s.ID() for s in self.population.Species for _ in range(s.NumIndividuals())]
        self._pool, self._told = self._told, {
            "ids": [d["id"] for d in data], "species": species, "data": data,
            "development": [self._genes(g) for g in genomes] if self.n_genes else None, "genes": None,
            "born": {}}  # id -> parents, once individuals() has derived them

    def individuals(self) -> Individuals:
        """The generation just told, in ``ask`` order: genome ids, parents (MultiNEAT records
        none: derived from the genes each shares with the generation before, :mod:`.parents`;
        none for generation 0), species, and each genome's genes (``nodes``: MultiNEAT's
        neuron genes; ``links``: its link genes), with ``development_genes`` when the run
        evolves some."""
        told, pool = self._told, self._pool
        if told is None:
            raise RuntimeError("individuals() before the first tell()")
        ids = told["ids"]
        if self.generation == 1:
            parents = [[] for _ in ids]  # the first population is made, not bred
        elif pool is None:
            parents = [None for _ in ids]  # the generation before is unknown
        else:
            # A genome of the generation before that is carried over (a species' champion
            # keeps its id) is the same individual, with the parents it was born of.
            known = set(pool["ids"])
            born = [i for i, k in enumerate(ids) if k not in known]
            if pool["genes"] is None:  # a resumed run's first generation: not read out yet
                pool["genes"] = [gene_values(d) for d in pool["data"]]
            told["genes"] = [gene_values(d) for d in told["data"]]  # the next generation's pool
            derived = dict(zip(born, derive([told["genes"][i] for i in born], pool["genes"], pool["ids"])))
            parents = [derived[i] if i in derived else pool["born"].get(k) for i, k in enumerate(ids)]
        told["born"] = dict(zip(ids, parents))
        node_fields = ("id", "type", "activation", "a", "b", "bias", "time_constant")
        link_keys = ("from", "to", "innovation", "weight", "recurrent")  # genome_data's; stored as:
        link_fields = ("source", "target", "innovation", "weight", "recurrent")
        data, development = told["data"], told["development"]

        node, link = itemgetter(*node_fields), itemgetter(*link_keys)

        def genome() -> dict:  # in the writer thread: plain data, a snapshot of the generation
            out = {"nodes": Genes(node_fields, [list(map(node, d["neurons"])) for d in data]),
                   "links": Genes(link_fields, [list(map(link, d["links"])) for d in data])}
            if development is not None:
                out["development_genes"] = development
            return out

        return Individuals(ids=list(told["ids"]), parents=parents, species=list(told["species"]), genome=genome)

    def history_values(self) -> dict:
        """The generation just told: its number of species, the compatibility threshold its
        genomes were divided into species with, and how many of those species have no
        member left in the next population."""
        if self._columns is None:
            raise RuntimeError("history_values() before the first tell()")
        return dict(self._columns)

    def best(self) -> dict:
        if self._best is None:
            g = self._genomes()[0]
            best = {"fitness": None, "genome": genome_data(g), "multineat": g.Serialize(), "generation": None}
            if self.n_genes:
                best["development_genes"] = self._genes(g)
        else:
            best = self._best
        data = {
            "learner": "multineat",
            "fitness": best["fitness"],
            "generation": best["generation"],
            "n_inputs": self.n_inputs,
            "n_outputs": self.n_outputs,
            "activations": int(self.config.activations),
            "closed_loop": bool(self.config.closed_loop),
            "genome": best["genome"],
            "multineat_genome": best["multineat"],  # without the genome traits: Serialize leaves them out
        }
        if self.n_genes:
            data["development_genes"] = list(best["development_genes"])
        return data

    @classmethod
    def controller_from(cls, data: dict) -> GenomeCandidates:
        """The best network from plain data, evaluated with numpy (MultiNEAT not needed); with
        its development genes (``development_genes``) if it has some."""
        genes = data.get("development_genes")
        return GenomeCandidates([data["genome"]], int(data.get("activations", 2)),
                                open_loop=not data.get("closed_loop", False),
                                genes=None if genes is None else np.array([genes], dtype=float))

    def digest(self) -> str:
        """A hash of the population's genomes (MultiNEAT's own serialization, then with
        development genes their values, which the serialization leaves out)."""
        h = hashlib.sha256()
        for g in self._genomes():
            h.update(g.Serialize().encode())
            if self.n_genes:
                h.update(" ".join(v.hex() for v in self._genes(g)).encode())
        return h.hexdigest()

    def state(self) -> dict:
        if self._asked is not None:
            raise RuntimeError("MultiNEAT learner state between ask() and tell(): save after tell()")
        state = {
            "format": STATE_FORMAT,
            "multineat_version": _version(),
            "seed": self.learner_seed,
            "generation": self.generation,
            "told": [list(f) for f in self.told],
            "digest": self.digest(),
        }
        if self._told is not None and self._told["born"]:
            # the parents of the generation just told, for those carried into the next one
            state["born"] = [[k, p] for k, p in self._told["born"].items()]
        if self.n_genes:  # the genes themselves come back with the replay (genome traits)
            state["development_genes"] = self.n_genes
        return state

    def load_state(self, state: dict) -> None:
        if state.get("format") != STATE_FORMAT:
            raise ValueError(f"not a MultiNEAT learner state (format {state.get('format')!r}, expected {STATE_FORMAT})")
        if state["seed"] != self.learner_seed:
            raise ValueError(f"MultiNEAT state of seed {state['seed']}; this learner has seed {self.learner_seed}")
        if state.get("development_genes", 0) != self.n_genes:
            raise ValueError(f"MultiNEAT state of {state.get('development_genes', 0)} development genes per genome; "
                             f"this learner has {self.n_genes}")
        self.population = self._new_population()
        self.generation, self.told, self._asked, self._best, self._columns = 0, [], None, None, None
        self._asked_data = self._told = self._pool = None
        last = len(state["told"]) - 1
        for i, fit in enumerate(state["told"]):
            # only the last generation told is the next one's pool of parents (individuals())
            self._tell([float(f) for f in fit], record=i == last)
        if self._told is not None:
            self._told["born"] = {k: p for k, p in state.get("born", [])}
        if self.digest() != state["digest"]:
            raise ValueError(
                f"MultiNEAT replay of {len(state['told'])} generations did not reproduce the saved population "
                f"(saved with multineat {state['multineat_version']}, this is {_version()})"
            )

    @staticmethod
    def library_version() -> str:
        return f"multineat {_version()}"
