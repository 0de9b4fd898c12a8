"""``development=sigmoid_onset``: the growth joints follow a logistic curve from ``start`` to
``end`` within each episode, half way at the individual's own onset (an evolved gene)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from morphdev.config import ConfigError, bounded
from morphdev.development import Development, Lifetimes, plan_from_stages, require_growth_joints


@dataclass
class SigmoidOnsetConfig:
    start: float = bounded(0.0, ge=0.0, le=1.0, help="stage of every growth joint at birth")
    end: float = bounded(1.0, ge=0.0, le=1.0, help="stage the growth joints develop towards")
    width: float = bounded(0.05, gt=0.0, le=1.0, help="the logistic curve's scale, as a fraction of the episode")

    def check(self, prefix: str) -> None:
        if self.start == self.end:
            raise ConfigError(f"{prefix}.start={self.start}: equal to {prefix}.end, nothing would develop")


class SigmoidOnsetDevelopment(Development):
    """Each genome's one gene, ``onset`` in [0, 1], is the fraction of the episode at which
    its body is half developed; the per-generation schedule's stage s moves the start
    towards the end (``start + s (end - start)``), as the built-in developments do."""

    within_lifetime = True

    def __init__(self, config, morphology, schedule, episode):
        super().__init__(config, morphology, schedule, episode)
        self.n_joints = require_growth_joints(morphology, "sigmoid_onset")

    @property
    def genes(self) -> tuple[str, ...]:
        return ("onset",)

    @property
    def values(self) -> tuple[str, ...]:
        return ("onset_s",)

    def _fractions(self, onset: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """How far each individual has developed at birth [P] and during each control step [P, K]."""
        k = self.episode.control_steps
        t = np.arange(1, k + 1, dtype=float) / k  # the end of each control step, as a fraction of the episode
        logistic = lambda x: 1.0 / (1.0 + np.exp(-(x - onset[:, None]) / self.config.width))  # noqa: E731
        return logistic(np.zeros(1))[:, 0], logistic(t)

    def lifetimes(self, generation: int, size: int, genes: np.ndarray | None = None) -> Lifetimes:
        c = self.config
        onset = np.asarray(genes, dtype=float)[:, 0]
        stage = self.stage(generation)
        first = c.start + stage * (c.end - c.start)
        at_birth, during = self._fractions(onset)
        to_stages = lambda f: np.repeat((first + (c.end - first) * f)[..., None], self.n_joints, axis=-1)  # noqa: E731
        body = self.morphology.body(first)
        plan = plan_from_stages(self.morphology, body, to_stages(at_birth), to_stages(during))
        return Lifetimes(body=body, stage=stage, quantity_stage=first, growth=plan,
                         values={"onset_s": onset * self.episode.duration})

    def describe(self, genes) -> dict:
        onset = float(np.asarray(genes, dtype=float).reshape(-1)[0])
        return {"genes": {"onset": onset}, "onset_s": onset * self.episode.duration}
