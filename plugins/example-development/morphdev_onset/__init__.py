"""morphdev-onset: an example third-party development (a sigmoid lifetime development with
an evolved onset), registered through the entry point ``onset = "morphdev_onset"``."""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .development import SigmoidOnsetConfig, SigmoidOnsetDevelopment

__version__ = "0.1.0"


@hookimpl
def morphdev_register(registry):
    registry.add("development", "sigmoid_onset", SigmoidOnsetDevelopment, config=SigmoidOnsetConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/development/sigmoid_onset.yaml -> development=sigmoid_onset
    return [str(Path(__file__).resolve().parent / "conf")]
