"""Trackers: a run's generations in TensorBoard (``tracker=tensorboard``) or MLflow
(``tracker=mlflow``), as hook plugins of the run (docs/trackers.md).

tensorboardX, tensorboard and mlflow are imported only when a run is tracked.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .config import MlflowConfig, TensorBoardConfig


def _tensorboard(config, **kwargs):
    from .tensorboard_tracker import TensorBoardTracker

    return TensorBoardTracker(config, **kwargs)


def _mlflow(config, **kwargs):
    from .mlflow_tracker import MlflowTracker

    return MlflowTracker(config, **kwargs)


TRACKERS = {"tensorboard": _tensorboard, "mlflow": _mlflow}


@hookimpl
def morphdev_register(registry):
    registry.add("tracker", "tensorboard", _tensorboard, config=TensorBoardConfig)
    registry.add("tracker", "mlflow", _mlflow, config=MlflowConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/tracker/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]


@hookimpl
def morphdev_run_start(run):
    """Track the run when its ``tracker`` group picks one of these trackers."""
    name = run.plan.names.get("tracker")
    if name in TRACKERS:
        TRACKERS[name](run.plan.configs["tracker"], run=run).attach(run)
