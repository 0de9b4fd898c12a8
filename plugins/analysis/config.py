"""Settings of the paper's analyzer (``python -m morphdev.analyze ... --set key=value``)."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import ConfigError, bounded

from .variants import DEFAULT_IGNORE, NONE, excluded


@dataclass
class PaperAnalyzerConfig:
    """What the paper's analysis compares and how it draws it."""

    alpha: float = bounded(0.05, gt=0.0, lt=1.0, help="significance level of the two-sided Mann-Whitney U tests")
    reference_until: int = bounded(0, ge=0, help="growth.until of the reference (0: no development)")
    fitness: str = bounded("best", choices=["best", "best_ever"],
                           help="history column compared: the generation's best (paper) or the best so far")
    similar_pct: float = bounded(10.0, gt=0.0,
                                 help="claim 'relative fitness similar across morphologies': max median difference, %")
    formats: list = bounded(["png", "svg"], help="figure formats (matplotlib savefig extensions)")
    by: list = bounded([], help="variant keys compared even where their values do not differ, e.g. [learner, sim.servo]"
                               " (python -m morphdev.analyze --by learner,sim.servo)")
    fill: dict = bounded({}, help="values of keys for the runs whose source does not record them (a runs.csv written "
                                 "without that column), e.g. {sim: mujoco}; those keys are variant keys "
                                 "(python -m morphdev.analyze --fill sim=mujoco)")
    ignore: list = bounded(list(DEFAULT_IGNORE),
                           help="keys (with their sub-keys) never taken as variant keys: they do not change a result")
    dpi: int = bounded(120, ge=50, le=600, help="PNG resolution")
    individuals: str = bounded("all", choices=["all", "none"],
                               help="draw each finished run's lineage, network and species figures from its "
                                    "individuals.parquet (all), or none")

    def check(self, prefix: str) -> None:
        for key in [*self.by, *self.ignore]:
            if not isinstance(key, str) or not key.strip():
                raise ConfigError(f"{prefix}.by/ignore: {key!r} is not a config key")
        for key, value in self.fill.items():
            if not isinstance(key, str) or not key.strip() or excluded(key, ()) or value is None or str(value) == NONE:
                raise ConfigError(f"{prefix}.fill: {key}={value} is not a variant key and value")
        for fmt in self.formats:
            if fmt not in ("png", "svg", "pdf"):
                raise ConfigError(f"{prefix}.formats={list(self.formats)}: {fmt} not allowed; choose from png, svg, pdf")
