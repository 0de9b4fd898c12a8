"""Settings of the MAP-Elites learner (``learner=mapelites``): every key lives under ``learner.``.

The policy's keys are ``learner=cmaes``'s (the same torch MLP, :class:`CmaesConfig`); the
archive's and emitters' follow; ``descriptor`` is the section of the behaviour descriptor,
chosen with ``learner/descriptor=<option>``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Optional  # noqa: F401  (Optional: CmaesConfig's annotations, resolved here)

from morphdev.config import ConfigError, bounded
from morphdev_plugins.cmaes.config import CmaesConfig

EMITTERS = ("gaussian", "iso_line", "cma_me", "cma_mae")


@dataclass
class MapElitesConfig(CmaesConfig):
    """MAP-Elites (pyribs) over the flat parameter vector of a torch policy."""

    population: int = bounded(50, ge=1, help="candidates per generation, shared equally by the emitters")
    sigma: float = bounded(
        0.2, gt=0.0,
        help="gaussian: the mutation's step; iso_line: its isotropic step; cma_me, cma_mae: CMA-ES's initial step "
             "(parameter units)")
    emitter: str = bounded(
        "gaussian", choices=list(EMITTERS),
        help="gaussian: MAP-Elites' mutation of random elites; iso_line: Iso+LineDD; cma_me: CMA-ME "
             "(improvement ranking); cma_mae: CMA-MAE (annealed thresholds)")
    emitters: int = bounded(1, ge=1, help="emitters, each asking population / emitters candidates a generation")
    line_sigma: float = bounded(0.2, ge=0.0, help="iso_line: the step along the line between two elites")
    archive: str = bounded("grid", choices=["grid", "cvt"], help="grid: equal cells per descriptor; cvt: "
                                                                  "centroidal Voronoi cells")
    bins: list[int] = bounded([5], ge=1, help="grid: cells per descriptor; one number for every descriptor")
    cvt_cells: int = bounded(100, ge=2, help="cvt: the number of cells")
    cvt_samples: int = bounded(10000, ge=2, help="cvt: points sampled for k-means to place the cells")
    learning_rate: float = bounded(0.01, gt=0.0, le=1.0, help="cma_mae: the archive's threshold learning rate")
    qd_offset: float = bounded(
        -1.0, help="objective floor (m): nothing at or below it enters the archive (unstable episodes "
                   "among them); QD score = sum over elites of (objective - qd_offset)")
    snapshot_every: int = bounded(10, ge=0, help="generations between archive snapshots (archives/) for "
                                                 "heatmaps over generations; 0: only the last")
    descriptor: Dict[str, Any] = field(
        default_factory=lambda: {"name": "duty_factor"},
        metadata={"help": "the behaviour descriptor's section: learner/descriptor=<option> picks it "
                          "(duty_factor, displacement)"})

    def check(self, prefix: str) -> None:
        super().check(prefix)
        if self.population % self.emitters:
            raise ConfigError(f"{prefix}.emitters={self.emitters}: must divide {prefix}.population="
                              f"{self.population} (each emitter asks as many candidates)")
        if self.emitter in ("cma_me", "cma_mae") and self.population // self.emitters < 2:
            raise ConfigError(f"{prefix}.population={self.population}: CMA-ES emitters need at least 2 "
                              "candidates each")
        if not isinstance(self.descriptor, dict) or not self.descriptor.get("name"):
            raise ConfigError(f"{prefix}.descriptor.name: missing; choose learner/descriptor=<option>")
        from morphdev.plugins import get_registry

        # the descriptor's own keys and ranges, before any work (its schema's one-line errors)
        get_registry().config("descriptor", self.descriptor["name"], self.descriptor, f"{prefix}.descriptor")
