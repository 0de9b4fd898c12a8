"""morphdev plugin ``multineat``: the paper's learner, MultiNEAT 0.12.

Registers without MultiNEAT installed (it is imported when a learner is built); using it
then fails with a message naming the extra ``morphdev[multineat]``.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .config import MultineatConfig
from .learner import GenomeCandidates, MultineatLearner

__all__ = ["GenomeCandidates", "MultineatConfig", "MultineatLearner"]


@hookimpl
def morphdev_register(registry):
    registry.add("learner", "multineat", MultineatLearner, config=MultineatConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
