"""The paper's parametric legged robots: quadruped, hexapod and octopod as one family."""
from __future__ import annotations

from morphdev import hookimpl

from .morphology import LeggedConfig, LeggedMorphology


@hookimpl
def morphdev_register(registry):
    registry.add("morphology", "legged", LeggedMorphology, config=LeggedConfig)
