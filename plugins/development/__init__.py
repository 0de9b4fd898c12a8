"""Developments: ``schedule`` (the paper's: one body per generation, fixed within the
episode), ``lifetime`` (each growth joint moves from a start to an end value during every
episode) and ``evolved`` (each genome's own start and end, evolved with its controller).
The interface is :class:`morphdev.development.Development`; docs/development.md."""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .evolved import EvolvedConfig, EvolvedDevelopment
from .lifetime import LifetimeConfig, LifetimeDevelopment
from .schedule import ScheduleConfig, ScheduleDevelopment


@hookimpl
def morphdev_register(registry):
    registry.add("development", "schedule", ScheduleDevelopment, config=ScheduleConfig)
    registry.add("development", "lifetime", LifetimeDevelopment, config=LifetimeConfig)
    registry.add("development", "evolved", EvolvedDevelopment, config=EvolvedConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
