"""morphdev plugin: the pybullet backend (``sim=pybullet``).

pybullet itself is imported only when a simulator is built, so listing plugins stays fast.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .config import PybulletConfig
from .simulator import PybulletSimulator

__all__ = ["PybulletConfig", "PybulletSimulator"]


@hookimpl
def morphdev_register(registry):
    # The class is the factory: the core reads its lifetime_growth (True: it takes growth
    # plans, development=lifetime) from it without building a simulator.
    registry.add("simulator", "pybullet", PybulletSimulator, config=PybulletConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
