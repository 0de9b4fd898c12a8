"""One session of a run as the hooks see it: the plan, the parts, the files and the loop's state.

The generation loop (:func:`morphdev.experiment.run_experiment`) keeps its state here and
hands this object to every hook (``run=``); the outputs (history.csv, best.json, the
checkpoint, the progress lines, a recording) are hook implementations reading it.
"""
from __future__ import annotations

import math
import time
from typing import Any

from .rundir import RunDir, history_fields
from .writer import Writer


class Run:
    """A run's session: what its hooks read, and the plugins registered for it.

    Set once: ``plan`` (:class:`morphdev.experiment.Plan`), ``path`` and ``files``
    (:class:`~morphdev.rundir.RunDir`), ``fingerprint`` (of the config, for the checkpoint),
    ``morphology``, ``growth``, ``learner``, ``evaluator``, ``development``, ``quantity`` (the morphology's
    :class:`~morphdev.morphology.GrowthQuantity`), ``fields`` (history.csv's columns) and
    ``description`` (what best.json and summary.json say about the setup).

    The state a checkpoint saves: ``rows`` (every finished generation's history row, those of
    earlier sessions first), ``evaluations``, ``best_ever``, ``best`` (best.json's content,
    None before the first generation) and ``wall_before`` (wall time of earlier sessions, s);
    ``last_saved`` is the last generation whose checkpoint is on disk (-1: none).

    ``writer`` (:class:`~morphdev.writer.Writer`) writes best.json and the checkpoint in the
    background: while a generation's hooks run, its checkpoint may still be on its way, so
    ``last_saved`` can be the generation before (it follows the writer, never runs ahead of
    the disk). ``pending`` is the generation's batch for the writer while the save hook runs.

    The generation just finished, while its hooks run: ``generation``, ``stage``, ``body``,
    ``lifetimes`` (the :class:`~morphdev.development.Lifetimes` it was scored on: each
    individual's body over its lifetime), ``result`` (the :class:`~morphdev.evaluator.Evaluation`),
    ``improved`` (its best beat every earlier one) and :attr:`last`.
    """

    def __init__(self, plan: Any, files: RunDir, fingerprint: str, parts: tuple, description: dict,
                 plugin_manager: Any):
        self.plan, self.files, self.path, self.fingerprint = plan, files, files.path, fingerprint
        self.morphology, self.growth, self.learner, self.evaluator, self.development = parts
        self.quantity = self.morphology.quantity
        # episode.fall adds the count of episodes that fell; without it, history.csv is as it was
        falls = ("fallen",) if plan.run.episode.fall != "none" else ()
        self.fields = history_fields(self.quantity.name,
                                     (*self.learner.history_columns, *self.development.history_columns(), *falls))
        self.description = description
        self.rows: list[dict] = []
        self.evaluations, self.best_ever, self.best, self.wall_before = 0, -math.inf, None, 0.0
        self.generation, self.stage, self.body, self.result, self.improved = -1, 0.0, None, None, False
        self.lifetimes = None
        self.writer = Writer()
        self.pending = None
        self.started = time.perf_counter()
        self._pm = plugin_manager
        self._plugins: list[Any] = []

    @property
    def last_saved(self) -> int:
        """The last generation whose checkpoint is on disk (-1: none)."""
        return self.writer.saved

    @last_saved.setter
    def last_saved(self, generation: int) -> None:  # a resumed run's, before its first generation
        self.writer.saved = generation

    @property
    def last(self) -> bool:
        """Whether the generation just finished is the run's last."""
        return self.generation == self.plan.run.generations - 1

    def wall(self) -> float:
        """The run's wall time so far (s, to the ms), earlier sessions included."""
        return round(self.wall_before + time.perf_counter() - self.started, 3)

    def register(self, plugin: Any) -> None:
        """Register ``plugin`` (an object with hook implementations) for this run's hooks."""
        self._pm.register(plugin)
        self._plugins.append(plugin)

    def unregister_all(self) -> None:
        """Unregister every plugin registered for the run (the run has ended)."""
        while self._plugins:
            self._pm.unregister(self._plugins.pop())

    def __repr__(self) -> str:  # short: hook tracing prints the arguments
        return f"Run({str(self.path)!r}, generation={self.generation})"

