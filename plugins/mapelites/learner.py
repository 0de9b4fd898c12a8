"""``learner=mapelites``: MAP-Elites (pyribs) over the parameters of ``learner=cmaes``'s torch policy.

Every generation the pyribs scheduler's emitters ask for ``population`` parameter vectors;
the core runs them as one batch of :class:`~morphdev_plugins.cmaes.learner.PolicyCandidates`
(open or closed loop, as ``learner=cmaes`` does), shows the learner the outcomes
(:meth:`MapElitesLearner.observe`: the behaviour descriptor of every episode), and the
learner tells the scheduler each candidate's objective (its fitness) and descriptors: the
archive keeps, in every cell of the descriptor space, the best controller that landed there.

An elite keeps the objective it was scored with, on the body of its generation: with growth,
an elite of an early generation was scored on shorter legs than the body of the last.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from morphdev.learner import Learner

from .config import MapElitesConfig

STATE_FORMAT = "morphdev.mapelites/1"
# The archive file a run leaves, and the folder of its snapshots over the generations.
ARCHIVE_FILE = "archive.npz"
SNAPSHOTS = "archives"


def _libraries():
    try:
        import ribs
        import torch
    except ImportError as err:  # pragma: no cover - depends on the installation
        raise ImportError(f"learner=mapelites needs ribs and torch: pip install 'morphdev[mapelites]' ({err})") from err
    return ribs, torch


def build_descriptor(config: MapElitesConfig):
    """The behaviour descriptor the learner's ``descriptor`` section names (the registry's)."""
    from morphdev.plugins import get_registry

    section = dict(config.descriptor)
    return get_registry().build("descriptor", section.get("name", "?"), section, "learner.descriptor")


class MapElitesLearner(Learner):
    """MAP-Elites on a torch MLP (see :class:`~.config.MapElitesConfig` for the keys).

    Seeds: the archive, each emitter and the CVT cells draw from their own generators, seeded
    from ``numpy.random.SeedSequence(seed)``; the policy's initial parameters (the emitters'
    ``x0``) are ``learner=cmaes``'s, torch's default initialisation under the seed.
    """

    #: Per-generation columns of history.csv (see :meth:`history_values`).
    history_columns = ("qd_score", "coverage", "elites", "archive_best")
    #: Given ``body=`` and ``episode=``, shown the outcomes (:class:`morphdev.learner.Learner`).
    behaviour_descriptors = True

    def __init__(self, config: MapElitesConfig, n_inputs: int, n_outputs: int, seed: int, body=None,
                 episode=None):
        super().__init__(config, n_inputs, n_outputs, seed)
        _libraries()
        from morphdev.episode import EpisodeConfig
        from morphdev_plugins.cmaes.policy import architecture, initial_vector

        if body is None:
            raise ValueError("learner=mapelites needs body= (the run's body) to lay out its descriptor space")
        self.arch = architecture(config, n_inputs, n_outputs)
        self.learner_seed = int(config.seed if config.seed is not None else seed)
        self.episode = episode or EpisodeConfig()
        self.descriptor = build_descriptor(config)
        self.names = list(self.descriptor.names(body))
        self.ranges = [(float(lo), float(hi)) for lo, hi in self.descriptor.ranges(body)]
        if len(self.ranges) != len(self.names) or not self.names:
            raise ValueError(f"descriptor {config.descriptor.get('name')}: {len(self.names)} names, "
                             f"{len(self.ranges)} ranges")
        self.x0 = initial_vector(self.arch, self.learner_seed, config.init)
        self.scheduler = self._new_scheduler()
        self.generation = 0
        self._asked: np.ndarray | None = None
        self._observed: tuple | None = None
        self._best_fitness: float | None = None
        self._best_params: np.ndarray | None = None

    @classmethod
    def needs_contacts(cls, config: MapElitesConfig) -> bool:
        from morphdev.plugins import get_registry

        name = dict(config.descriptor).get("name", "?")
        return bool(getattr(get_registry().entry("descriptor", name, key="learner.descriptor.name").factory,
                            "needs_contacts", False))

    # -- the archive, emitters and scheduler ----------------------------------------------
    @property
    def bins(self) -> list[int]:
        """Cells per descriptor of a grid archive."""
        bins = list(self.config.bins)
        if len(bins) == 1:
            return bins * len(self.names)
        if len(bins) != len(self.names):
            from morphdev.config import ConfigError

            raise ConfigError(f"learner.bins={bins}: one number, or one per descriptor ({', '.join(self.names)})")
        return bins

    def _archive(self, seed: int, learning_rate: float | None = None):
        from .archives import EXTRA_FIELDS, FlooredCVTArchive, FlooredGridArchive

        c = self.config
        common = dict(solution_dim=len(self.x0), ranges=self.ranges, qd_score_offset=float(c.qd_offset),
                      extra_fields=EXTRA_FIELDS, seed=seed, floor=float(c.qd_offset))
        if learning_rate is not None:  # CMA-MAE: thresholds annealed from the floor
            common.update(learning_rate=learning_rate, threshold_min=float(c.qd_offset))
        if c.archive == "grid":
            return FlooredGridArchive(dims=self.bins, **common)
        return FlooredCVTArchive(centroids=int(c.cvt_cells), samples=int(c.cvt_samples), **common)

    def _new_scheduler(self):
        from ribs.emitters import EvolutionStrategyEmitter, GaussianEmitter, IsoLineEmitter
        from ribs.schedulers import Scheduler

        c = self.config
        seeds = [int(s) for s in np.random.SeedSequence(self.learner_seed).generate_state(2 + c.emitters)]
        mae = c.emitter == "cma_mae"
        archive = self._archive(seeds[0], float(c.learning_rate) if mae else None)
        result = self._archive(seeds[1]) if mae else None
        batch = c.population // c.emitters
        es = "sep_cma_es" if c.diagonal else "cma_es"
        emitters = []
        for s in seeds[2:]:
            if c.emitter == "gaussian":
                emitters.append(GaussianEmitter(archive, sigma=float(c.sigma), x0=self.x0, batch_size=batch, seed=s))
            elif c.emitter == "iso_line":
                emitters.append(IsoLineEmitter(archive, iso_sigma=float(c.sigma), line_sigma=float(c.line_sigma),
                                               x0=self.x0, batch_size=batch, seed=s))
            else:  # CMA-ME (Fontaine et al. 2020) or CMA-MAE (Fontaine and Nikolaidis 2023)
                emitters.append(EvolutionStrategyEmitter(
                    archive, x0=self.x0, sigma0=float(c.sigma), es=es, batch_size=batch, seed=s,
                    ranker="imp" if mae else "2imp", selection_rule="mu" if mae else "filter",
                    restart_rule="basic" if mae else "no_improvement"))
        return Scheduler(archive, emitters, result_archive=result)

    @property
    def archive(self):
        """The archive of elites (CMA-MAE's result archive: the best found per cell)."""
        return self.scheduler.result_archive

    # -- ask, observe, tell -----------------------------------------------------------------
    def ask(self):
        from morphdev_plugins.cmaes.learner import PolicyCandidates
        from morphdev_plugins.cmaes.policy import PolicyBatch

        if self._asked is None:
            with self._blas():
                self._asked = np.asarray(self.scheduler.ask(), dtype=float)
        return PolicyCandidates(PolicyBatch(self.arch, self._asked, self.config.device, self.config.dtype),
                                open_loop=not self.arch["closed_loop"])

    def _blas(self):
        from morphdev_plugins.cmaes.blas import blas_threads

        return blas_threads(self.config.blas_threads)

    def observe(self, evaluation, body) -> None:
        """The descriptors of the generation's episodes, for :meth:`tell`."""
        raw = evaluation.raw
        if raw is None:
            raise RuntimeError("learner=mapelites: the evaluation has no raw outcomes to describe")
        described = np.asarray(self.descriptor.describe(body, raw, self.episode), dtype=float)
        if described.shape != (len(evaluation.fitness), len(self.names)):
            raise RuntimeError(f"descriptor {self.config.descriptor.get('name')}: describe() gave shape "
                               f"{list(described.shape)}; expected [{len(evaluation.fitness)}, {len(self.names)}]")
        self._observed = (described, np.asarray(evaluation.unstable, dtype=bool), float(body.stage))

    def tell(self, fitness: np.ndarray) -> None:
        if self._asked is None:
            raise RuntimeError("tell() before ask()")
        if self._observed is None:
            raise RuntimeError("tell() before observe(): learner=mapelites needs the episodes' descriptors")
        fit = np.asarray(fitness, dtype=float).reshape(-1)
        if fit.shape[0] != self._asked.shape[0]:
            raise ValueError(f"{fit.shape[0]} fitness values for {self._asked.shape[0]} candidates")
        described, unstable, stage = self._observed
        lo, hi = np.array(self.ranges).T
        # Outside the ranges: the nearest cell. An unstable episode's (maybe NaN) never enters:
        # its objective is put at the floor.
        measures = np.clip(np.where(np.isfinite(described), described, lo), lo, hi)
        invalid = unstable | ~np.isfinite(fit) | ~np.all(np.isfinite(described), axis=1)
        objective = np.where(invalid, float(self.config.qd_offset), fit)
        n = len(fit)
        with self._blas():
            self.scheduler.tell(objective, measures, generation=np.full(n, self.generation, dtype=np.int32),
                                stage=np.full(n, stage))
        ok = np.where(invalid, -np.inf, fit)
        i = int(np.argmax(ok))
        if np.isfinite(ok[i]) and (self._best_fitness is None or ok[i] > self._best_fitness):
            self._best_fitness = float(ok[i])
            self._best_params = self._asked[i].copy()
        self._asked = None
        self._observed = None
        self.generation += 1

    def history_values(self) -> dict:
        """The archive after the generation just told: ``qd_score`` (sum of objective -
        qd_offset over its elites), ``coverage`` (the fraction of cells filled), ``elites``
        and ``archive_best`` (its best objective; NaN while it is empty)."""
        stats = self.archive.stats
        best = stats.obj_max
        return {"qd_score": float(stats.qd_score), "coverage": float(stats.coverage), "elites": int(stats.num_elites),
                "archive_best": float("nan") if best is None else float(best)}

    # -- results -----------------------------------------------------------------------------
    def best(self) -> dict:
        x = self._best_params if self._best_params is not None else self.x0
        return {"learner": "mapelites", "fitness": self._best_fitness, "params": x.tolist(),
                "architecture": dict(self.arch)}

    @classmethod
    def controller_from(cls, data: dict):
        from morphdev_plugins.cmaes.learner import CmaesLearner

        return CmaesLearner.controller_from(data)

    def archive_arrays(self, parameters: bool = True) -> dict[str, np.ndarray]:
        """The archive as plain arrays (``archive.npz``): one row per elite, in cell order:
        ``cell`` (pyribs' index), ``descriptors`` [N, D], ``objective``, ``generation``,
        ``stage``, ``params`` [N, P] (``parameters``); then the space: ``names``, ``lower``,
        ``upper``, ``bins`` (grid) or ``centroids`` (cvt), and the policy's ``architecture``
        and the ``qd_offset`` (as JSON text and a number)."""
        import json

        data = self.archive.data()
        order = np.argsort(data["index"], kind="stable")
        out = {"cell": data["index"][order].astype(np.int64), "descriptors": data["measures"][order],
               "objective": data["objective"][order], "generation": data["generation"][order].astype(np.int64),
               "stage": data["stage"][order]}
        if parameters:
            out["params"] = data["solution"][order]
        lo, hi = np.array(self.ranges).T
        out.update(names=np.array(self.names), lower=lo, upper=hi, archive=np.array(self.config.archive),
                   qd_offset=np.array(float(self.config.qd_offset)), architecture=np.array(json.dumps(self.arch)),
                   descriptor=np.array(json.dumps(dict(self.config.descriptor))))
        if self.config.archive == "grid":
            out["bins"] = np.array(self.bins, dtype=np.int64)
        else:
            out["centroids"] = np.asarray(self.archive.centroids, dtype=float)
        return out

    @classmethod
    def elite(cls, run_dir: Any, cell: str) -> dict:
        from .files import read_archive, select_cell

        data = read_archive(Path(run_dir) / ARCHIVE_FILE)
        row = select_cell(data, cell)
        return {"controller": {"learner": "mapelites", "fitness": float(data["objective"][row]),
                               "params": data["params"][row].tolist(), "architecture": data["architecture"]},
                "fitness": float(data["objective"][row]), "generation": int(data["generation"][row]),
                "stage": float(data["stage"][row]), "cell": int(data["cell"][row]),
                "descriptors": dict(zip(data["names"], map(float, data["descriptors"][row])))}

    # -- checkpoints ---------------------------------------------------------------------------
    def state(self) -> dict:
        ribs, _ = _libraries()
        from .ribsstate import encode

        return {
            "format": STATE_FORMAT,
            "ribs_version": ribs.__version__,
            "seed": self.learner_seed,
            "dimension": len(self.x0),
            "descriptors": self.names,
            "generation": self.generation,
            "scheduler": encode(self.scheduler),
            "asked": None if self._asked is None else self._asked.tolist(),
            "best_fitness": self._best_fitness,
            "best_params": None if self._best_params is None else self._best_params.tolist(),
        }

    def load_state(self, state: dict) -> None:
        ribs, _ = _libraries()
        from .ribsstate import restore

        if state.get("format") != STATE_FORMAT:
            raise ValueError(f"not a MAP-Elites learner state (format {state.get('format')!r}, expected {STATE_FORMAT})")
        if state["dimension"] != len(self.x0) or state["seed"] != self.learner_seed or state["descriptors"] != self.names:
            raise ValueError(f"MAP-Elites state of dimension {state['dimension']} / seed {state['seed']} / descriptors "
                             f"{state['descriptors']} does not fit this learner (dimension {len(self.x0)}, seed "
                             f"{self.learner_seed}, descriptors {self.names})")
        if state["ribs_version"] != ribs.__version__:
            raise ValueError(f"MAP-Elites state written by ribs {state['ribs_version']}; this is ribs {ribs.__version__}")
        self.scheduler = self._new_scheduler()
        restore(self.scheduler, state["scheduler"])
        self.generation = int(state["generation"])
        self._asked = None if state["asked"] is None else np.asarray(state["asked"], dtype=float)
        self._observed = None
        self._best_fitness = state["best_fitness"]
        self._best_params = None if state["best_params"] is None else np.asarray(state["best_params"], dtype=float)

    @staticmethod
    def library_version() -> str:
        ribs, torch = _libraries()
        return f"ribs {ribs.__version__}, torch {torch.__version__}"
