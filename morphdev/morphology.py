"""The Morphology interface: a parametric robot that yields a body at each growth stage."""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

from .body import Body


class Morphology(ABC):
    """Constructed as ``cls(config)``.

    ``stage`` runs from 0 (not grown) to 1 (fully grown); what grows is the morphology's
    business (the legged family extends its legs' prismatic joints).
    """

    def __init__(self, config: Any):
        self.config = config

    @abstractmethod
    def body(self, stage: float) -> Body:
        """The engine-neutral body at growth ``stage`` in [0, 1]."""

    @abstractmethod
    def growth_quantity(self, stage: float) -> float:
        """The grown quantity reported in the history (the legged family: leg length, m)."""
