"""The paper's parametric legged robots: quadruped, hexapod and octopod as one family."""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .morphology import LeggedConfig, LeggedMorphology


@hookimpl
def morphdev_register(registry):
    registry.add("morphology", "legged", LeggedMorphology, config=LeggedConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
