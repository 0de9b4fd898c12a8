"""morphdev plugin ``cmaes``: CMA-ES (pycma) over a torch policy.

Registering imports neither torch nor pycma; they load when a learner is built.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .config import CmaesConfig
from .learner import CmaesLearner, PolicyCandidates

__all__ = ["CmaesConfig", "CmaesLearner", "PolicyCandidates"]


@hookimpl
def morphdev_register(registry):
    registry.add("learner", "cmaes", CmaesLearner, config=CmaesConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
