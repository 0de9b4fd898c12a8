"""Trackers: a run's generations in TensorBoard (``tracker=tensorboard``) or MLflow
(``tracker=mlflow``), as hook plugins of the run (docs/trackers.md).

tensorboardX, tensorboard and mlflow are imported only when a run is tracked.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl
from morphdev.config import ConfigError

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
    if name not in TRACKERS:
        return
    try:
        TRACKERS[name](run.plan.configs["tracker"], run=run).attach(run)
    except Exception as err:  # a store that cannot be opened: one line, before any generation
        text = str(err).strip().splitlines()
        raise ConfigError(f"tracker={name}: cannot open its store: {type(err).__name__}: "
                          f"{text[0] if text else 'no message'}") from None
