"""The Tracker interface: a run's numbers in an experiment tracker (TensorBoard, MLflow, ...).

A tracker is a plugin for the run, as a recorder is: the plugin that provides it registers
it when the run's ``tracker`` group names it (hook ``morphdev_run_start``, then
:meth:`Tracker.attach`). It then gets every generation's row of the history as scalars
(:meth:`Tracker.scalars`: ``fitness/best``, ``body/leg_length_m``, ...) and the run's end.

Resume: a run continued after ``kill -9`` repeats, bit-identically, the generations after its
last checkpoint, and the tracker's store may already hold some of them (or miss some before
it that it was not told of). :meth:`Tracker.open` reports, per scalar, the last generation
the store holds; :meth:`attach` writes the saved rows it lacks and from then on a scalar is
written only for generations after that one, so every generation is in the store once.

A tracker never moves the run's random generators (Python's, numpy's, torch's): every call
into it runs between a save and a restore of their states (:func:`keeping_generators`), so a
tracked run's history.csv is that of the same run untracked.
"""
from __future__ import annotations

import contextlib
import dataclasses
from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any, Iterator

from . import checkpoint
from .hookspecs import hookimpl

# history.csv's columns, grouped into the tracker's scalar names (``<group>/<column>``); the
# morphology's growth quantity joins ``body``, the learner's and the development's own
# columns ``learner`` and ``development``.
FITNESS_COLUMNS = ("best", "best_ever", "median", "mean", "q25", "q75")
RUN_COLUMNS = ("evaluations", "unstable", "wall_s")


@contextlib.contextmanager
def keeping_generators() -> Iterator[None]:
    """Run the block with the global random generators' states put back afterwards."""
    state = checkpoint.rng_state()
    try:
        yield
    finally:
        checkpoint.set_rng_state(state)


def scalar_names(quantity: str, learner_columns, development_columns) -> dict[str, str]:
    """history.csv column -> the tracker's scalar name, for a run's columns."""
    names = {c: f"fitness/{c}" for c in FITNESS_COLUMNS}
    names.update({"stage": "body/stage", quantity: f"body/{quantity}"})
    names.update({c: f"run/{c}" for c in RUN_COLUMNS})
    names.update({c: f"learner/{c}" for c in learner_columns})
    names.update({c: f"development/{c}" for c in development_columns})
    return names


def run_params(run) -> dict[str, Any]:
    """The run's config as flat parameters: ``generations``, ``seed``, ``episode.<key>``, each
    group's option (``morph: quadruped``), plugin (``morph.name: legged``) and keys
    (``morph.legs: 4``). Values are str, int, float or bool; a list is its text (``[0.1, 0.2]``)."""
    def plain(value: Any) -> Any:
        return value if isinstance(value, (str, int, float, bool)) else str(value)

    p = run.plan
    out: dict[str, Any] = {}
    for key, value in _flat(dataclasses.asdict(p.run)).items():
        out[key] = plain(value)
    options = run.description["summary"].get("options", {})
    for group, name in p.names.items():
        if options.get(group) is not None:
            out[group] = plain(options[group])
        out[f"{group}.name"] = name
        config = p.configs[group]
        if dataclasses.is_dataclass(config):
            for key, value in _flat(dataclasses.asdict(config), group).items():
                out[key] = plain(value)
    return out


def _flat(data: dict, prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict):
            out.update(_flat(value, name))
        else:
            out[name] = value
    return out


class Tracker(ABC):
    """Constructed as ``cls(config, run=Run)``; the plugin then calls :meth:`attach`.

    ``config`` is the tracker's validated schema instance, ``run_dir`` the run directory,
    ``names`` history.csv's column -> scalar name (:func:`scalar_names`) and ``held`` the
    last generation the store holds per scalar name (set by :meth:`attach`).
    """

    def __init__(self, config: Any, run):
        self.config = config
        self.run_dir = Path(run.path)
        self.names = scalar_names(run.quantity.name, run.learner.history_columns,
                                  run.development.history_columns())
        self.held: dict[str, int] = {}
        self._ended = False

    @abstractmethod
    def open(self, run) -> dict[str, int]:
        """Open the store for ``run`` (a new one, or the one a resumed run wrote before);
        return, per scalar name, the last generation it holds (empty for a new store)."""

    @abstractmethod
    def log(self, generation: int, scalars: dict[str, float]) -> None:
        """Write one generation's scalars (only those the store lacks)."""

    @abstractmethod
    def finish(self, run, summary: dict | None) -> None:
        """The run's end: ``summary`` is summary.json's content, None if the run stopped
        (Ctrl-C, SIGTERM, a failed write). Write what comes at the end, then let go of the store."""

    def scalars(self, row: dict) -> dict[str, float]:
        """A history row's numbers by scalar name (columns :attr:`names` does not know keep
        their own name); ``generation`` is the step, not a scalar."""
        out = {}
        for column, value in row.items():
            if column == "generation" or isinstance(value, str) or value is None:
                continue
            out[self.names.get(column, column)] = float(value)
        return out

    def attach(self, run) -> None:
        """Track ``run`` (:class:`morphdev.run.Run`) from here on: open the store, write the
        saved generations it lacks, then every later one through the hooks."""
        with keeping_generators():
            self.held = dict(self.open(run))
            for row in run.rows:
                self._write(row)
        run.register(self)

    def _write(self, row: dict) -> None:
        g = int(row["generation"])
        new = {name: v for name, v in self.scalars(row).items() if g > self.held.get(name, -1)}
        if new:
            self.log(g, new)
            self.held.update(dict.fromkeys(new, g))

    @hookimpl
    def morphdev_generation_end(self, record: dict) -> None:
        """Each finished generation's scalars."""
        with keeping_generators():
            self._write(record)

    @hookimpl(trylast=True)
    def morphdev_run_end(self, run, summary: dict | None) -> None:
        """After the core's own end (summary.json is on disk when the run finished)."""
        if not self._ended:
            self._ended = True
            with keeping_generators():
                self.finish(run, summary)
