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
    ``development``, ``simulator``, ``learner``, ``evaluator``, ``analyzer``, ``recorder``,
    ``tracker``. ``factory`` is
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
def morphdev_run_start(run) -> None:
    """Called once per session of a run, before its first generation, in the main process.

    ``run`` is the :class:`morphdev.run.Run`: the plan, the built parts, the run directory
    and, on a resume, the generations saved before (``run.rows``). A plugin with state for
    the run registers an object whose methods are hook implementations with
    ``run.register(obj)``: it then gets this run's generation hooks and ``morphdev_run_end``
    (not this call), and is unregistered when the run ends. The core registers its own
    outputs so (history.csv, best.json, checkpoint.json, summary.json, the progress lines);
    the rerun recorder registers itself when ``record.name`` is ``rerun``, a tracker when the
    ``tracker`` group names it. Return nothing.
    """


@hookspec
def morphdev_generation_save(generation: int, record: dict, run) -> None:
    """Store finished generation ``generation`` (row ``record``, as in ``morphdev_generation_end``).

    The core's implementations append the row to history.csv (a wrapper: the row is cut off
    again if a later write fails), build best.json (``tryfirst``), the generation's part of
    individuals.parquet and checkpoint.json (``trylast``) and hand them to the run's writer
    thread, which writes them in that order while the next generation runs; an implementation
    may add a file of its own to that batch, before the checkpoint, with
    ``run.pending.writes.append(write)`` (``write()`` runs in the writer thread: it must write
    only data built beforehand, and raise ``WriteFailed`` if it cannot). When this hook is called, the previous generation's files
    are on disk and the row is in history.csv. The checkpoint is the commit point: anything
    written before it is written again, identically, when a resumed run repeats the generation,
    so an implementation here must write only what a repeat rewrites the same (one registered
    by ``run.register`` and marked ``trylast`` runs after the checkpoint is queued; it is on
    disk, ``run.last_saved``, by the next generation's save). Return nothing; an exception
    stops the run.
    """


@hookspec
def morphdev_generation_end(generation: int, record: dict, run_dir: str, run) -> None:
    """Called after every generation's evaluation and save hook, in the main process (its
    checkpoint may still be on its way to disk: ``run.last_saved`` says which one is there).

    ``record`` is the generation's row of ``history.csv`` as a dict (generation, stage, the
    morphology's growth quantity such as leg_length_m, best, median, ...); ``run_dir`` the run
    directory. ``run`` (:class:`morphdev.run.Run`) also holds the generation's ``body`` and
    evaluation ``result``. Reporters (progress, recorders, loggers) implement this. Return
    nothing; an exception stops the run.
    """


@hookspec
def morphdev_run_end(run, summary) -> None:
    """Called once when a session of a run ends, in the main process.

    ``summary`` is summary.json's content after the run's last generation (the core's
    implementation writes the file), or None when the session stopped early (Ctrl-C,
    SIGTERM, a failed write, an error): close files here either way. Return nothing.
    """
