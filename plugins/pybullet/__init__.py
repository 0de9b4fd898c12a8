"""morphdev plugin: the pybullet backend (``sim=pybullet``).

pybullet itself is imported only when a simulator is built, so listing plugins stays fast.
"""
from __future__ import annotations

from morphdev import hookimpl

from .config import PybulletConfig
from .simulator import PybulletSimulator

__all__ = ["PybulletConfig", "PybulletSimulator"]


@hookimpl
def morphdev_register(registry):
    registry.add("simulator", "pybullet", PybulletSimulator, config=PybulletConfig)
