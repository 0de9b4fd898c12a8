"""Evaluators: how a generation's episodes are spread over the machine."""
from __future__ import annotations

from morphdev import hookimpl

from .serial import SerialConfig, SerialEvaluator


@hookimpl
def morphdev_register(registry):
    registry.add("evaluator", "serial", SerialEvaluator, config=SerialConfig)
