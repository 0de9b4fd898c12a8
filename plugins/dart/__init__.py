"""morphdev plugin: the DART backend (``sim=dart``), dartpy 6.20.

``import morphdev_plugins.dart`` stays cheap: dartpy is imported only when the first body
is compiled (``builder.py``), not when the plugin registers.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .config import DartConfig
from .simulator import DartSimulator

__all__ = ["DartConfig", "DartSimulator"]


@hookimpl
def morphdev_register(registry):
    # The class is the factory: the core reads its lifetime_growth (True: it takes growth
    # plans, development=lifetime) from it without building a simulator.
    registry.add("simulator", "dart", DartSimulator, config=DartConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
