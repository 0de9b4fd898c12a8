"""Growth schedules: ``none`` (the reference) and ``linear`` (the paper's leg growth)."""
from __future__ import annotations

from morphdev import hookimpl

from .schedules import LinearConfig, LinearGrowth, NoGrowth, NoGrowthConfig


@hookimpl
def morphdev_register(registry):
    registry.add("growth", "none", NoGrowth, config=NoGrowthConfig)
    registry.add("growth", "linear", LinearGrowth, config=LinearConfig)
