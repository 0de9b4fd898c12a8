"""The archives ``learner=mapelites`` builds: pyribs' grid and CVT archives with a floor.

An episode whose objective is at or below the floor (``learner.qd_offset``), or that blew
up, never enters: pyribs' own ``threshold_min`` filters only with CMA-MAE's learning rate,
whose batch threshold update is not MAP-Elites' "replace if better". The floor drops such
rows before pyribs' ``add`` and reports them as not added (status 0, value objective -
floor), which the emitters rank last.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from ribs.archives import CVTArchive, GridArchive

# Extra data stored with every elite: when it was scored, and on which body.
EXTRA_FIELDS = {"generation": ((), np.int32), "stage": ((), np.float64)}


class _Floor:
    """``add`` keeps only rows whose objective is above ``self.floor``."""

    floor: float = -np.inf

    def add(self, solution, objective, measures, **fields) -> dict[str, np.ndarray]:
        objective = np.asarray(objective, dtype=float)
        keep = objective > self.floor
        if keep.all():
            return super().add(solution, objective, measures, **fields)
        info = {"status": np.zeros(len(objective), dtype=np.int32), "value": objective - self.floor}
        if keep.any():
            rows = lambda a: None if a is None else np.asarray(a)[keep]
            added = super().add(rows(solution), objective[keep], rows(measures),
                                **{k: rows(v) for k, v in fields.items()})
            info["status"][keep] = added["status"]
            info["value"][keep] = added["value"]
        return info


class FlooredGridArchive(_Floor, GridArchive):
    """pyribs' ``GridArchive`` with a floor (module docstring)."""

    def __init__(self, *, floor: float, **kwargs: Any):
        super().__init__(**kwargs)
        self.floor = float(floor)


class FlooredCVTArchive(_Floor, CVTArchive):
    """pyribs' ``CVTArchive`` with a floor (module docstring)."""

    def __init__(self, *, floor: float, **kwargs: Any):
        super().__init__(**kwargs)
        self.floor = float(floor)
