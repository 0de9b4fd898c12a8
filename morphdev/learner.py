"""The Learner interface: ask for a population of controllers, tell it their fitness.

A learner never sees the simulator. It hands out :class:`Candidates`, which turn the
episode's inputs into controller outputs in [0, 1] (one per controlled joint); the core maps
those to joint targets with the body's ranges. Open-loop candidates give the whole
population's outputs as one array, computed in the main process (no genome is pickled).

Closed loop: a learner whose config has ``closed_loop: true`` hands out candidates with
``open_loop = False``; each controller then gets, at every control step, the open-loop inputs
followed by the observation (the controlled joints' positions, rad or m, one per control
output). :func:`input_size` is the one place that says how many inputs that is.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

#: The open-loop inputs of every control step (:func:`morphdev.episode.open_loop_inputs`):
#: the sine of the control step and the bias.
OPEN_LOOP_INPUTS = 2


def is_closed_loop(config: Any) -> bool:
    """Whether a learner config asks for closed-loop controllers (its ``closed_loop`` key;
    a learner without the key is open loop)."""
    return bool(getattr(config, "closed_loop", False))


def input_size(config: Any, n_controls: int) -> int:
    """The number of inputs of a controller that the learner configured by ``config`` builds
    for a body with ``n_controls`` controlled joints.

    Open loop: the open-loop inputs alone. Closed loop: those, then the observation the
    simulators' closed-loop path feeds back (:meth:`morphdev.simulator.Simulator.simulate_policy`:
    the controlled joints' positions, one per controlled joint). The evaluator builds each
    step's input vector in that order (:meth:`morphdev.evaluator.Evaluator.simulate_closed_loop`).
    """
    return OPEN_LOOP_INPUTS + (int(n_controls) if is_closed_loop(config) else 0)


class Candidates(ABC):
    """One generation's controllers, as the evaluator needs them."""

    #: True when outputs depend on time alone (the paper's controllers).
    open_loop: bool = True
    #: Each controller's development genes [size, n] in [0, 1] when the run's development
    #: evolves some (:attr:`morphdev.development.Development.genes`); None otherwise.
    genes: np.ndarray | None = None

    @property
    @abstractmethod
    def size(self) -> int:
        """Number of controllers."""

    @abstractmethod
    def outputs(self, inputs: np.ndarray) -> np.ndarray:
        """Outputs in [0, 1] for the input sequence ``inputs`` [K, I]: shape [size, K, A]."""

    def policy(self, index: int) -> Callable[[np.ndarray], np.ndarray]:
        """Closed-loop controller ``index``: an input vector [I] (the step's open-loop inputs,
        then the observation: :func:`input_size`) -> outputs in [0, 1] [A]. A vector of
        another length raises ValueError."""
        raise NotImplementedError(f"{type(self).__name__} is open loop only")


@dataclass
class Genes:
    """One kind of gene of every individual of a generation, as rows.

    ``rows[i]`` lists individual i's genes, each gene a tuple (or list) of the values named by
    ``fields`` (numbers, strings or booleans): individuals.parquet stores them as a list of
    structs per individual (``nodes``, ``links`` ...)."""

    fields: tuple[str, ...]
    rows: list[list[tuple]]


@dataclass
class Individuals:
    """The generation just told, one entry per candidate in the order of the last ``ask``.

    ``ids``: each individual's id (the library's genome key; unique within the run, and the
    same id in a later generation is the same individual, e.g. an elite carried over).
    ``parents``: each individual's parents' ids (one or two; empty for one made from nothing,
    as generation 0's; None where unknown). ``species``: each individual's species id (None:
    the learner has no species). ``genome``: the genomes as plain data, column name -> a
    :class:`Genes` or one list of numbers per individual (``params``, ``development_genes``);
    or a function returning that dict, called in the run's writer thread while the next
    generation runs (for genomes that take a while to read out and that nothing changes any
    more, e.g. a population's genomes after reproduction has made the next one).
    """

    ids: list[int]
    parents: list[list[int] | None]
    species: list[int] | None = None
    genome: dict[str, Any] | Callable[[], dict[str, Any]] = field(default_factory=dict)


#: How a learner knows its individuals' parents (:attr:`Learner.parents`).
PARENTS = {
    "recorded": "recorded by the learning library as it makes each offspring",
    "derived": "derived from the genes each offspring shares with the generation before (the library records none)",
    "none": "none: each generation is sampled from a search distribution, not bred from parents",
}


class Learner(ABC):
    """A search over controllers, driven by the generation loop with ask/tell.

    Constructed as ``cls(config, n_inputs, n_outputs, seed)``, with ``n_inputs`` from
    :func:`input_size` (a closed-loop learner is told its observation's size too). A learner
    that evolves development genes says so by a true ``development_genes`` attribute on its
    registered factory; it is then given ``development_genes=n`` when the run's development
    has n genes per genome, and its candidates carry them (:attr:`Candidates.genes`, in
    [0, 1]), as do :meth:`best` (key ``development_genes``) and :meth:`controller_from`. ``ask``
    then ``tell`` once per generation, in that order. ``state``/``load_state`` round-trip everything needed to
    continue bit-identically, as JSON-compatible data (numbers, strings, lists, dicts).

    A learner may contribute columns to history.csv: it names them in
    :attr:`history_columns` and returns their values from :meth:`history_values`.

    A learner that judges behaviour, not fitness alone (quality diversity), says so by a true
    ``behaviour_descriptors`` attribute on its registered factory: it is then also given
    ``body=`` (the body at the run's first stage) and ``episode=`` (the
    :class:`~morphdev.episode.EpisodeConfig`), and :meth:`observe` shows it each
    generation's raw outcomes before :meth:`tell`. If it reads contacts, its
    :meth:`needs_contacts` says so and the simulator reports them.
    """

    #: Extra per-generation columns of history.csv, in order, after the core's own.
    history_columns: tuple[str, ...] = ()
    #: How :meth:`individuals` knows the parents: a key of :data:`PARENTS`.
    parents: str = "none"

    def __init__(self, config: Any, n_inputs: int, n_outputs: int, seed: int):
        self.config = config
        self.n_inputs = n_inputs
        self.n_outputs = n_outputs
        self.seed = seed

    @abstractmethod
    def ask(self) -> Candidates:
        """The controllers to evaluate this generation."""

    @abstractmethod
    def tell(self, fitness: np.ndarray) -> None:
        """Fitness of the candidates of the last ``ask``, same order; higher is better."""

    def observe(self, evaluation: Any, body: Any) -> None:
        """The generation's :class:`~morphdev.evaluator.Evaluation` (its ``raw`` outcomes,
        contacts included when :meth:`needs_contacts`) and the body it was scored on, after
        the episodes and before :meth:`tell`. Called for every learner; the default does
        nothing."""

    @classmethod
    def needs_contacts(cls, config: Any) -> bool:
        """Whether a learner with ``config`` reads the links' ground contacts from
        :meth:`observe`'s outcomes (the simulator is then asked to report them). Default False."""
        return False

    @classmethod
    def elite(cls, run_dir: Any, cell: str) -> dict:
        """A learner that keeps an archive of elites: the one in cell ``cell`` of the run in
        ``run_dir`` (a path), as best.json has the best (keys ``controller`` for
        :meth:`controller_from`, ``fitness``, ``generation``, ``stage``, ``cell``).
        ``python -m morphdev.replay <run> --cell ...`` replays it. Others raise ValueError."""
        raise ValueError(f"{cls.__name__} keeps no archive of elites; replay its best without --cell")

    @abstractmethod
    def best(self) -> dict:
        """The best controller seen so far as plain data, with at least ``fitness``.

        ``controller_from(best())`` must rebuild it (for replay) without the learner.
        """

    @classmethod
    @abstractmethod
    def controller_from(cls, data: dict) -> Candidates:
        """Rebuild a one-controller :class:`Candidates` from :meth:`best`'s data."""

    def history_values(self) -> dict[str, Any]:
        """This learner's history.csv values for the generation just told.

        Called by the generation loop after each ``tell``: a dict with exactly the names of
        :attr:`history_columns` as keys and plain numbers (int, float) as values. They are
        stored with the row (in the checkpoint too), so they need not be part of ``state``.
        """
        return {}

    def individuals(self) -> Individuals | None:
        """Every individual of the generation just told (called after each ``tell``, like
        :meth:`history_values`), for individuals.parquet; None (the default): the file then
        holds each individual's position, fitness and unstable flag alone.

        Must not change the learner nor draw from any random generator (a run is the same
        with individuals.parquet on or off), and the data must be the learner's no longer:
        the next generation may run while it is written.
        """
        return None

    def state(self) -> dict:
        """Everything needed to resume, as JSON-compatible data."""
        raise NotImplementedError(f"{type(self).__name__} cannot save its state")

    def load_state(self, state: dict) -> None:
        """Restore what :meth:`state` returned."""
        raise NotImplementedError(f"{type(self).__name__} cannot restore its state")

    @staticmethod
    def library_version() -> str:
        """The learning library's version, for summary.json."""
        return "none"
