"""Recordings with rerun: curves over generations, the best individual's episodes as boxes."""
from __future__ import annotations

from morphdev import hookimpl

from .config import RerunConfig


def _recorder(config, **kwargs):
    from .recorder import RerunRecorder  # rerun-sdk is imported only when a run records

    return RerunRecorder(config, **kwargs)


@hookimpl
def morphdev_register(registry):
    registry.add("recorder", "rerun", _recorder, config=RerunConfig)


@hookimpl
def morphdev_run_start(run):
    """Record the run when its ``record`` group picks this recorder (``record.name: rerun``)."""
    if run.plan.names.get("record") == "rerun":
        _recorder(run.plan.configs["record"], run_dir=run.path, names=run.plan.names).attach(run)
