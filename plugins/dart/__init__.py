"""morphdev plugin: the DART backend (``sim=dart``), dartpy 6.20.

``import morphdev_plugins.dart`` stays cheap: dartpy is imported only when the first body
is compiled (``builder.py``), not when the plugin registers.
"""
from __future__ import annotations

from morphdev import hookimpl

from .config import DartConfig
from .simulator import DartSimulator

__all__ = ["DartConfig", "DartSimulator"]


@hookimpl
def morphdev_register(registry):
    registry.add("simulator", "dart", DartSimulator, config=DartConfig)
