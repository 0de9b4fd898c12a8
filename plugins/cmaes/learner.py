"""``learner=cmaes``: CMA-ES (pycma) over the parameters of a torch policy.

The search runs in numpy (pycma); a generation's candidates are a [P, D] parameter matrix
whose control sequences come from one batched torch call (:class:`~.policy.PolicyBatch`).
torch and pycma are imported when a learner is built, not when the plugin registers.

Development genes (``development_genes=n``, e.g. ``development=evolved``) are n more
dimensions of the search vector, after the policy's parameters, starting at 0.5 and searched
with the same step size; :func:`gene_map` maps each into [0, 1].
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from morphdev.learner import Candidates, Individuals, Learner

STATE_FORMAT = "morphdev.cmaes/1"
# pycma minimizes -fitness; a non-finite fitness (never produced by the core) ranks last.
_WORST = 1e300


def gene_map(x: np.ndarray) -> np.ndarray:
    """Development genes in [0, 1] from their search coordinates: reflection at 0 and 1
    (a triangle wave of period 2, the identity on [0, 1]).

    Not clipping: a clipped coordinate beyond a bound has the same fitness wherever it is, so
    CMA-ES gets no signal there and its mean and step size drift; reflected, every coordinate
    means a different gene near the bounds, the landscape stays continuous, nothing is flat,
    and the bounds themselves are reached (stage 0 or 1: no development). Not a logistic map
    either, which never reaches 0 or 1 and compresses the genes near them. Inside [0, 1] a
    coordinate is its gene, bit for bit.
    """
    t = np.mod(np.asarray(x, dtype=float), 2.0)
    return np.where(t > 1.0, 2.0 - t, t)


def _libraries():
    try:
        import cma
        import torch
    except ImportError as err:  # pragma: no cover - depends on the installation
        raise ImportError(f"learner=cmaes needs torch and cma: pip install 'morphdev[cmaes]' ({err})") from err
    return cma, torch


class PolicyCandidates(Candidates):
    """A generation of torch policies: outputs [P, K, A] from one batched forward (open
    loop), or one policy at a time step by step (closed loop, ``open_loop=False``)."""

    def __init__(self, batch, open_loop: bool = True, genes: np.ndarray | None = None):
        self.batch = batch
        self.open_loop = open_loop
        self.genes = genes  # development genes [P, n] in [0, 1], or None

    @property
    def size(self) -> int:
        return self.batch.size

    def outputs(self, inputs: np.ndarray) -> np.ndarray:
        return self.batch.forward(inputs)

    def policy(self, index: int):
        """Policy ``index`` on one input vector [n_inputs] -> outputs [A] in [0, 1]."""
        n = self.batch.arch["n_inputs"]

        def act(x: np.ndarray) -> np.ndarray:
            x = np.asarray(x, dtype=float).reshape(-1)
            if x.shape[0] != n:
                raise ValueError(f"cmaes policy: {x.shape[0]} inputs for a policy built with {n} "
                                 "(the learner's n_inputs must be morphdev.learner.input_size)")
            return self.batch.forward_index(index, x[None, :])[0]

        return act


class CmaesLearner(Learner):
    """CMA-ES on a torch MLP (see :class:`~.config.CmaesConfig` for the keys).

    Seeds: pycma draws its samples from its own ``numpy.random.RandomState(seed)`` (pycma's
    ``randn`` option, so numpy's global generator is neither used nor reseeded) and the
    start mean is torch's default initialisation under ``torch.manual_seed(seed)`` inside
    ``torch.random.fork_rng`` (torch's global generator is left as it was).

    With ``development_genes=n`` the search vector ends with n development coordinates (see
    the module docstring); without (n = 0) it is the policy's parameters alone, as before.
    """

    #: Per-generation column of history.csv (see :meth:`history_values`).
    history_columns = ("sigma",)
    #: This learner evolves development genes (:class:`morphdev.learner.Learner`).
    development_genes = True
    #: CMA-ES samples each generation from its search distribution: no individual has parents.
    parents = "none"

    def __init__(self, config: Any, n_inputs: int, n_outputs: int, seed: int, development_genes: int = 0):
        super().__init__(config, n_inputs, n_outputs, seed)
        _libraries()
        from .policy import architecture

        self.n_genes = int(development_genes)
        self.arch = architecture(config, n_inputs, n_outputs)
        self.learner_seed = int(config.seed if config.seed is not None else seed)
        self.es, self.rng = self._new_strategy()
        self.generation = 0
        self._asked: np.ndarray | None = None
        self._best_fitness: float | None = None
        self._best_params: np.ndarray | None = None
        self._sigma: float | None = None
        self._told: np.ndarray | None = None  # the search vectors of the generation just told

    def _new_strategy(self):
        cma, _ = _libraries()
        from .policy import initial_vector

        x0 = initial_vector(self.arch, self.learner_seed, self.config.init)
        if self.n_genes:  # the development coordinates, each in the middle of [0, 1]
            x0 = np.concatenate([x0, np.full(self.n_genes, 0.5)])
        rng = np.random.RandomState(self.learner_seed % 2**32)
        opts = {
            "popsize": int(self.config.population),
            "randn": rng.randn,
            "seed": math.nan,  # no reseeding of numpy's global generator (randn is our own)
            "CMA_diagonal": bool(self.config.diagonal),
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
        }
        return cma.CMAEvolutionStrategy(x0, float(self.config.sigma), opts), rng

    @property
    def dimension(self) -> int:
        """Length of the vector CMA-ES searches (the policy's parameters, then the development
        coordinates)."""
        return int(self.es.N)

    def _split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Search vectors [P, N] -> the policies' parameters [P, D] and their development
        genes [P, n] in [0, 1] (None without)."""
        if not self.n_genes:
            return x, None
        d = x.shape[1] - self.n_genes
        return x[:, :d], gene_map(x[:, d:])

    def ask(self) -> PolicyCandidates:
        from .policy import PolicyBatch

        from .blas import blas_threads

        if self._asked is None:
            with blas_threads(self.config.blas_threads):
                self._asked = np.array(self.es.ask(), dtype=float)
        params, genes = self._split(self._asked)
        return PolicyCandidates(PolicyBatch(self.arch, params, self.config.device, self.config.dtype),
                                open_loop=not self.arch["closed_loop"], genes=genes)

    def tell(self, fitness: np.ndarray) -> None:
        if self._asked is None:
            raise RuntimeError("tell() before ask()")
        fit = np.asarray(fitness, dtype=float).reshape(-1)
        if fit.shape[0] != self._asked.shape[0]:
            raise ValueError(f"{fit.shape[0]} fitness values for {self._asked.shape[0]} candidates")
        cost = np.where(np.isfinite(fit), -fit, _WORST)
        self._sigma = float(self.es.sigma)  # the step size these candidates were drawn with
        from .blas import blas_threads

        with blas_threads(self.config.blas_threads):
            self.es.tell(list(self._asked), cost.tolist())
        i = int(np.argmax(np.where(np.isfinite(fit), fit, -np.inf)))
        if np.isfinite(fit[i]) and (self._best_fitness is None or fit[i] > self._best_fitness):
            self._best_fitness = float(fit[i])
            self._best_params = self._asked[i].copy()
        self._told = self._asked.copy()
        self._asked = None
        self.generation += 1

    def history_values(self) -> dict:
        """The generation just told: ``sigma``, the CMA-ES step size its candidates were drawn with."""
        if self._sigma is None:
            raise RuntimeError("history_values() before the first tell()")
        return {"sigma": self._sigma}

    def individuals(self) -> Individuals:
        """The generation just told, in ``ask`` order: ids numbering every candidate of the
        run (generation x population + position), no parents (CMA-ES samples from its
        distribution), no species, each candidate's policy ``params`` and, when the run
        evolves some, its ``development_genes`` in [0, 1]."""
        if self._told is None:
            raise RuntimeError("individuals() before the first tell()")
        params, genes = self._split(self._told)
        n = params.shape[0]
        first = (self.generation - 1) * n
        genome = {"params": params.tolist()}
        if genes is not None:
            genome["development_genes"] = genes.tolist()
        return Individuals(ids=list(range(first, first + n)), parents=[[] for _ in range(n)], species=None,
                           genome=genome)

    def best(self) -> dict:
        x = self._best_params if self._best_params is not None else np.asarray(self.es.mean, dtype=float)
        params, genes = self._split(x[None, :])
        best = {
            "learner": "cmaes",
            "fitness": self._best_fitness,
            "params": params[0].tolist(),
            "architecture": dict(self.arch),
        }
        if genes is not None:
            best["development_genes"] = genes[0].tolist()
        return best

    @classmethod
    def controller_from(cls, data: dict) -> PolicyCandidates:
        _libraries()
        from .policy import PolicyBatch

        arch = data["architecture"]
        genes = data.get("development_genes")
        return PolicyCandidates(PolicyBatch(arch, np.asarray([data["params"]], dtype=float)),
                                open_loop=not arch.get("closed_loop", False),
                                genes=None if genes is None else np.array([genes], dtype=float))

    def state(self) -> dict:
        cma, _ = _libraries()
        from .cmastate import encode

        name, keys, pos, has_gauss, cached = self.rng.get_state()
        state = {
            "format": STATE_FORMAT,
            "cma_version": cma.__version__,
            "seed": self.learner_seed,
            "dimension": self.dimension,
            "generation": self.generation,
            "es": encode(self.es),
            "rng": {"name": name, "keys": keys.tolist(), "pos": int(pos), "has_gauss": int(has_gauss),
                    "cached_gaussian": float(cached)},
            "asked": None if self._asked is None else self._asked.tolist(),
            "best_fitness": self._best_fitness,
            "best_params": None if self._best_params is None else self._best_params.tolist(),
        }
        if self.n_genes:  # the search vectors (es, asked, best_params) end with their coordinates
            state["development_genes"] = self.n_genes
        return state

    def load_state(self, state: dict) -> None:
        cma, _ = _libraries()
        from .cmastate import restore

        if state.get("format") != STATE_FORMAT:
            raise ValueError(f"not a CMA-ES learner state (format {state.get('format')!r}, expected {STATE_FORMAT})")
        if state.get("development_genes", 0) != self.n_genes:
            raise ValueError(f"CMA-ES state of {state.get('development_genes', 0)} development genes; this "
                             f"learner has {self.n_genes}")
        if state["dimension"] != self.dimension or state["seed"] != self.learner_seed:
            raise ValueError(
                f"CMA-ES state of dimension {state['dimension']} / seed {state['seed']} does not fit this "
                f"learner (dimension {self.dimension}, seed {self.learner_seed})"
            )
        if state["cma_version"] != cma.__version__:
            raise ValueError(f"CMA-ES state written by cma {state['cma_version']}; this is cma {cma.__version__}")
        self.es, self.rng = self._new_strategy()
        restore(self.es, state["es"])
        r = state["rng"]
        self.rng.set_state((r["name"], np.asarray(r["keys"], dtype=np.uint32), r["pos"], r["has_gauss"],
                            r["cached_gaussian"]))
        self.generation = int(state["generation"])
        self._asked = None if state["asked"] is None else np.asarray(state["asked"], dtype=float)
        self._best_fitness = state["best_fitness"]
        self._best_params = None if state["best_params"] is None else np.asarray(state["best_params"], dtype=float)

    @staticmethod
    def library_version() -> str:
        cma, torch = _libraries()
        return f"cma {cma.__version__}, torch {torch.__version__}"
