"""The Morphology interface: a parametric robot that yields a body at each growth stage."""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from .body import Body


@dataclass(frozen=True)
class GrowthQuantity:
    """What a morphology's growth is measured in, as a run reports it.

    Attributes:
        name: The column of history.csv (and the key of best.json; ``final_<name>`` in
            summary.json), with its unit in it by convention (``leg_length_m``).
        unit: Shown after the value in the progress line (``m``; empty for none).
        label: Shown before the value in the progress line (``leg``; empty: ``name``).
    """

    name: str
    unit: str = ""
    label: str = ""

    def text(self, value: float) -> str:
        """The quantity in a progress line: ``leg 0.1375 m``."""
        unit = f" {self.unit}" if self.unit else ""
        return f"{self.label or self.name} {value:.4f}{unit}"


class Morphology(ABC):
    """Constructed as ``cls(config)``.

    ``stage`` runs from 0 (not grown) to 1 (fully grown); what grows is the morphology's
    business (the legged family extends its legs' prismatic joints). ``quantity`` names
    what :meth:`growth_quantity` measures; a morphology sets its own (the legged family:
    ``GrowthQuantity("leg_length_m", "m", "leg")``), as a class attribute or in ``__init__``.
    """

    #: What :meth:`growth_quantity` measures; this default names no body part.
    quantity: GrowthQuantity = GrowthQuantity("growth")

    def __init__(self, config: Any):
        self.config = config

    @abstractmethod
    def body(self, stage: float) -> Body:
        """The engine-neutral body at growth ``stage`` in [0, 1]."""

    @abstractmethod
    def growth_quantity(self, stage: float) -> float:
        """The grown quantity at ``stage``, in the unit of :attr:`quantity` (history.csv's column)."""

    def growth_setpoints(self, stages: np.ndarray) -> np.ndarray:
        """The growth joints' setpoints at per-joint stages ``stages`` [..., G] (one stage per
        growth joint, in ``Body.growth_joints`` order), for a development that moves them
        within an episode or per individual (:mod:`morphdev.development`).

        By default each joint's setpoint moves linearly from its value in ``body(0)`` to its
        value in ``body(1)``; a morphology whose growth joints move otherwise overrides it.
        """
        lo = np.asarray(self.body(0.0).growth_setpoints, dtype=float)
        hi = np.asarray(self.body(1.0).growth_setpoints, dtype=float)
        return lo + np.asarray(stages, dtype=float) * (hi - lo)

    def description(self) -> dict:
        """Facts about this morphology for a reader of a run's best.json and summary.json
        (plain data, e.g. the legged family's ``{"legs": 4, "grows": "leg_length"}``), placed
        beside ``morph`` and ``morph_plugin``; by default none. The run's own keys (``morph``,
        ``growth``, ``development``, ...) cannot be set here."""
        return {}

    def start_heights(self, stages: np.ndarray) -> np.ndarray:
        """The root's start height (m) of bodies whose growth joints start at per-joint
        stages ``stages`` [P, G]: [P].

        By default the height of ``body(s)`` for the largest stage s of each body (the
        longest leg stands on the ground), interpolated linearly between ``body(0)`` and
        ``body(1)``; a morphology whose start height is not linear in its stage overrides it.
        """
        lo, hi = self.body(0.0).start_height, self.body(1.0).start_height
        top = np.max(np.asarray(stages, dtype=float), axis=-1)
        return lo + top * (hi - lo)
