"""``evolved``: each genome carries its own development, evolved with its controller.

Genes (each in [0, 1], a stage): ``start`` and ``end`` (one pair for all growth joints, or
with ``per_joint`` one pair per joint, ``start_<joint>``, ``end_<joint>``); the body goes
from start to end within each episode. With ``lifetime=false`` a genome has one stage
(``stage``, or one per joint) and its body is fixed within the episode: development evolved
per individual without ontogeny. Heterochrony and genetic assimilation show in history.csv's
``dev_`` columns: whether the evolved ends converge to the starts (the change goes to 0).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from morphdev.config import bounded

from .stages import StagedDevelopment


@dataclass
class EvolvedConfig:
    per_joint: bool = bounded(False, help="one gene pair per growth joint (legged: per leg), else one for all")
    lifetime: bool = bounded(True, help="true: start and end genes, the body develops within each episode; "
                             "false: one stage gene, the body fixed within the episode")


class EvolvedDevelopment(StagedDevelopment):
    """Each individual's start and end stages are its genes (:attr:`genes`, in [0, 1])."""

    option = "evolved"

    def __init__(self, config, morphology, schedule, episode):
        super().__init__(config, morphology, schedule, episode)
        self.within_lifetime = bool(config.lifetime)
        self.per_joint_values = bool(config.per_joint)
        kinds = ("start", "end") if config.lifetime else ("stage",)
        if config.per_joint:
            self._genes = tuple(f"{k}_{j}" for k in kinds for j in self.joints)
        else:
            self._genes = kinds

    @property
    def genes(self) -> tuple[str, ...]:
        return self._genes

    def _stages(self, genes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(start, end) stages [P, G] of genes [P, len(genes)]."""
        genes = np.asarray(genes, dtype=float)
        if genes.ndim != 2 or genes.shape[1] != len(self._genes):
            raise ValueError(f"development genes must be [P, {len(self._genes)}] ({', '.join(self._genes)}); "
                             f"got {list(genes.shape)}")
        n = len(self.joints)
        per = n if self.config.per_joint else 1
        start = np.broadcast_to(genes[:, :per], (len(genes), n))
        end = np.broadcast_to(genes[:, per : 2 * per], (len(genes), n)) if self.config.lifetime else start
        return start, end

    def lifetimes(self, generation, size, genes=None):
        if genes is None:
            raise ValueError("development=evolved: the learner gave no development genes")
        start, end = self._stages(genes)
        return self.staged_lifetimes(generation, start, end)

    def describe(self, genes) -> dict:
        genes = np.asarray(genes, dtype=float).reshape(1, -1)
        start, end = self._stages(genes)
        quantity = self.morphology.growth_quantity
        name = self.morphology.quantity.name
        return {"genes": dict(zip(self._genes, map(float, genes[0]))),
                "joints": self.joints,
                f"start_{name}": [float(quantity(s)) for s in start[0]],
                f"end_{name}": [float(quantity(s)) for s in end[0]]}
