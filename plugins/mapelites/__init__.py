"""morphdev plugin ``mapelites``: MAP-Elites (pyribs) over the torch policies of ``learner=cmaes``.

Uses the ``cmaes`` plugin's policy (``morphdev_plugins.cmaes.policy``), so that both learners
search the same controllers; its behaviour descriptors are plugins of kind ``descriptor``
(the ``descriptors`` plugin's, or a third party's). Registering imports neither pyribs nor
torch; they load when a learner is built.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .config import MapElitesConfig
from .learner import MapElitesLearner

__all__ = ["MapElitesConfig", "MapElitesLearner"]


@hookimpl
def morphdev_register(registry):
    registry.add("learner", "mapelites", MapElitesLearner, config=MapElitesConfig)


@hookimpl
def morphdev_config_dirs():
    return [str(Path(__file__).resolve().parent / "conf")]


@hookimpl
def morphdev_run_start(run):
    # the archive's files, for a run of this learner only
    if isinstance(run.learner, MapElitesLearner):
        from .files import ArchiveFiles

        run.register(ArchiveFiles(run.learner))
