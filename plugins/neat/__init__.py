"""``learner=neat``: NEAT on neat-python 2.0.0 with the authors' MultiNEAT settings as defaults.

Importing this package does not import neat-python; the learner imports it when built.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .config import NeatConfig
from .learner import NeatLearner

__all__ = ["NeatConfig", "NeatLearner"]


@hookimpl
def morphdev_register(registry):
    registry.add("learner", "neat", NeatLearner, config=NeatConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
