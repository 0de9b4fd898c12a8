"""The plugin contract: every hook a plugin of the ``morphdev`` entry-point group may implement.

A plugin is a module (or object) named by an entry point in the group ``morphdev``::

    [project.entry-points.morphdev]
    spider = "morphdev_spider.plugin"

and implements hooks with ``@morphdev.hookimpl``. The built-in plugins in ``plugins/`` use
exactly this mechanism.
"""
from __future__ import annotations

import pluggy

PROJECT = "morphdev"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def morphdev_register(registry) -> None:
    """Add factories to ``registry``; called once per process when the registry is built.

    Call ``registry.add(kind, name, factory, config=SchemaDataclass)`` for each thing the
    plugin provides. ``kind`` is one of ``registry.KINDS``: ``morphology``, ``growth``,
    ``simulator``, ``learner``, ``evaluator``, ``analyzer``, ``recorder``. ``factory`` is
    called as the kind's interface documents (e.g. ``Simulator(config, episode)``), with
    ``config`` an instance of the schema dataclass, already validated. Return nothing.
    Importing heavy libraries (engines, torch) inside the factory, not at module level, keeps
    ``python -m morphdev.plugins`` and the CLI's start fast.
    """


@hookspec
def morphdev_config_dirs() -> list[str]:
    """Directories (absolute paths) holding Hydra config groups this plugin ships.

    Each directory is laid out like ``conf/``: ``morph/spider.yaml`` becomes the option
    ``morph=spider``. They are appended to Hydra's search path. Return a list of paths.
    """


@hookspec
def morphdev_generation_end(generation: int, record: dict, run_dir: str) -> None:
    """Called after every generation's evaluation and checkpoint, in the main process.

    ``record`` is the generation's row of ``history.csv`` as a dict (generation, stage,
    leg_length_m, best, median, ...). Reporters (progress, loggers) implement this. Return
    nothing; an exception stops the run.
    """
