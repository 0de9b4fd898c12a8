"""Evaluators: how a generation's episodes are spread over the machine.

``serial`` (the reference), ``batched`` (one native multi-threaded engine call), ``pool``
(persistent worker processes), ``ray`` (Ray actors, optional extra) and ``auto`` (the
default: batched for native-batch engines, else pool). See docs/evaluators.md.
Importing this package imports no engine and not Ray.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .config import AutoConfig, BatchedConfig, PoolConfig, RayConfig
from .serial import SerialConfig, SerialEvaluator


def batched_evaluator(config: BatchedConfig, spec):
    from .batched import BatchedEvaluator

    return BatchedEvaluator(config, spec)


def pool_evaluator(config: PoolConfig, spec):
    from .pool import PoolEvaluator

    return PoolEvaluator(config, spec)


def ray_evaluator(config: RayConfig, spec):
    from .raycluster import RayEvaluator

    return RayEvaluator(config, spec)


def auto_evaluator(config: AutoConfig, spec):
    from .auto import auto_evaluator as build

    return build(config, spec)


@hookimpl
def morphdev_register(registry):
    registry.add("evaluator", "serial", SerialEvaluator, config=SerialConfig)
    registry.add("evaluator", "batched", batched_evaluator, config=BatchedConfig)
    registry.add("evaluator", "pool", pool_evaluator, config=PoolConfig)
    registry.add("evaluator", "ray", ray_evaluator, config=RayConfig)
    registry.add("evaluator", "auto", auto_evaluator, config=AutoConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
