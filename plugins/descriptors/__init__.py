"""morphdev plugin ``descriptors``: behaviour descriptors for quality-diversity learners.

``duty_factor``: the fraction of the episode each foot is on the ground (Cully et al. 2015);
``displacement``: the direction and length of the front point's horizontal displacement.
Options: ``learner/descriptor=duty_factor`` (``learner=mapelites``'s default) or
``learner/descriptor=displacement``.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .displacement import Displacement, DisplacementConfig
from .duty_factor import DutyFactor, DutyFactorConfig

__all__ = ["Displacement", "DisplacementConfig", "DutyFactor", "DutyFactorConfig"]


@hookimpl
def morphdev_register(registry):
    registry.add("descriptor", "duty_factor", DutyFactor, config=DutyFactorConfig)
    registry.add("descriptor", "displacement", Displacement, config=DisplacementConfig)


@hookimpl
def morphdev_config_dirs():
    return [str(Path(__file__).resolve().parent / "conf")]
