"""morphdev plugin ``cmaes``: CMA-ES (pycma) over a torch policy.

Registering imports neither torch nor pycma; they load when a learner is built.
"""
from __future__ import annotations

from morphdev import hookimpl

from .config import CmaesConfig
from .learner import CmaesLearner, PolicyCandidates

__all__ = ["CmaesConfig", "CmaesLearner", "PolicyCandidates"]


@hookimpl
def morphdev_register(registry):
    registry.add("learner", "cmaes", CmaesLearner, config=CmaesConfig)
