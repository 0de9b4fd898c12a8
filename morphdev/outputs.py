"""The files a run writes, each a plugin the core registers for the run (:class:`morphdev.run.Run`).

Order matters for resume: best.json and the history row are written before the checkpoint,
which is the commit point (a resumed run repeats the generation after the checkpoint and
rewrites both identically). Hence best.json ``tryfirst``, the checkpoint ``trylast``, and
history.csv as a wrapper around both, so that the row is cut off again if a write after it
fails (history.csv then stays that of the last saved generation).
"""
from __future__ import annotations

import contextlib

from . import checkpoint
from .hookspecs import hookimpl
from .rundir import WriteFailed


class History:
    """history.csv: the header (and a resumed run's saved rows), then one row per generation."""

    @hookimpl
    def morphdev_run_start(self, run) -> None:
        run.files.write_history(run.rows, run.fields)

    @hookimpl(wrapper=True)
    def morphdev_generation_save(self, record: dict, run):
        size = run.files.append_history(record, run.fields)
        try:
            return (yield)
        except WriteFailed:
            with contextlib.suppress(OSError):
                run.files.truncate_history(size)
            raise


class Best:
    """best.json: the best controller so far, rewritten whenever a generation beats it."""

    @hookimpl
    def morphdev_run_start(self, run) -> None:
        if run.best is not None and not (run.path / "best.json").exists():
            run.files.write_best(run.best)  # moved away (or lost): the checkpoint holds it

    @hookimpl(tryfirst=True)
    def morphdev_generation_save(self, generation: int, record: dict, run) -> None:
        if not run.improved:
            return
        name = run.quantity.name
        run.best = {
            "learner": run.plan.names["learner"], "fitness": run.best_ever, "generation": generation,
            "stage": run.stage, name: record[name], **run.description["best"], "sim": run.plan.names["sim"],
            "controller": run.learner.best(),
        }
        run.files.write_best(run.best)


class Checkpoint:
    """checkpoint.json: everything to continue after this generation, bit-identically."""

    @hookimpl(trylast=True)
    def morphdev_generation_save(self, generation: int, run) -> None:
        checkpoint.save(run.path, {
            "fingerprint": run.fingerprint, "generation": generation, "learner": learner_state(run.learner),
            "rng": checkpoint.rng_state(), "rows": run.rows, "evaluations": run.evaluations,
            "best_ever": run.best_ever, "best": run.best, "wall_s": run.wall(),
        })


class Summary:
    """summary.json, after the run's last generation."""

    @hookimpl(tryfirst=True)
    def morphdev_run_end(self, run, summary: dict | None) -> None:
        if summary is not None:
            run.files.write_summary(summary)


def core_outputs() -> list:
    """The core's output plugins, registered for every run."""
    return [History(), Best(), Checkpoint(), Summary()]


def learner_state(learner) -> dict | None:
    """The learner's state, or None for a learner that cannot save one (no resume then)."""
    try:
        return learner.state()
    except NotImplementedError:
        return None
