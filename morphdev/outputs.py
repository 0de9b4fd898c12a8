"""The files a run writes, each a plugin the core registers for the run (:class:`morphdev.run.Run`),
and summary.json's content.

Order matters for resume: best.json, the history row and the generation's other files
(individuals.parquet's part, :mod:`morphdev.individuals`) are written before the checkpoint,
which is the commit point (a resumed run repeats the generation after the checkpoint and
rewrites both identically). Hence best.json ``tryfirst``, the checkpoint ``trylast``, and
history.csv as a wrapper around both, so that the row is cut off again if a write after it
fails (history.csv then stays that of the last saved generation).

The history row is appended at once (one unbuffered write); best.json and the checkpoint go
to the run's writer (:class:`morphdev.writer.Writer`) as one batch, best.json first. Their
text is encoded here, on the main thread: a learner's state may share lists and arrays with
the learner, which the next generation changes while the writer is still writing. What the
writer thread does is what waits for the disk: write, fsync, rename.
"""
from __future__ import annotations

import contextlib
import platform

import numpy as np

from . import __version__, checkpoint
from .hookspecs import hookimpl
from .rundir import WriteFailed, encode_json


class History:
    """history.csv: the header (and a resumed run's saved rows), then one row per generation."""

    @hookimpl
    def morphdev_run_start(self, run) -> None:
        run.files.write_history(run.rows, run.fields)

    @hookimpl(wrapper=True)
    def morphdev_generation_save(self, record: dict, run):
        size = run.files.append_history(record, run.fields)
        run.pending = _Batch(run.files, size)
        try:
            return (yield)
        except WriteFailed:
            with contextlib.suppress(OSError):
                run.files.truncate_history(size)
            raise
        finally:
            run.pending = None  # submitted by the checkpoint, or dropped with the generation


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
        controller = run.learner.best()
        run.best = {
            "learner": run.plan.names["learner"], "fitness": run.best_ever, "generation": generation,
            "stage": run.stage, name: record[name], **run.description["best"], "sim": run.plan.names["sim"],
            "controller": controller,
        }
        if run.development.genes:  # what the best individual's own development genes mean
            run.best["development"] = {**run.best["development"],
                                       "individual": run.development.describe(controller.get("development_genes"))}
        run.pending.best = encode_json(run.best)


class Checkpoint:
    """checkpoint.json: everything to continue after this generation, bit-identically."""

    @hookimpl(trylast=True)
    def morphdev_generation_save(self, generation: int, run) -> None:
        run.pending.checkpoint = checkpoint.encode({
            "fingerprint": run.fingerprint, "generation": generation, "learner": learner_state(run.learner),
            "rng": checkpoint.rng_state(), "rows": run.rows, "evaluations": run.evaluations,
            "best_ever": run.best_ever, "best": run.best, "wall_s": run.wall(),
        })
        run.writer.submit(generation, run.pending)


class _Batch:
    """One generation's writes for the run's writer: best.json (if it improved), then
    ``writes`` (other files of the generation, e.g. its individuals, each a function that an
    output's save hook added), then the checkpoint; if any fails, the generation's history
    row (at ``size``) is cut off again."""

    def __init__(self, files, size: int):
        self.files, self.size = files, size
        self.best: str | None = None
        self.writes: list = []
        self.checkpoint: str | None = None

    def __call__(self) -> None:
        try:
            if self.best is not None:
                self.files.write_best_text(self.best)
            for write in self.writes:
                write()
            checkpoint.write(self.files.path, self.checkpoint)
        except WriteFailed:
            with contextlib.suppress(OSError):
                self.files.truncate_history(self.size)
            raise


class Summary:
    """summary.json, after the run's last generation."""

    @hookimpl(tryfirst=True)
    def morphdev_run_end(self, run, summary: dict | None) -> None:
        if summary is not None:
            run.files.write_summary(summary)


def summary_of(run) -> dict:
    """summary.json's content after the run's last generation."""
    last, p = run.rows[-1], run.plan
    name = run.quantity.name
    return {
        "final_best": last["best"], "best_ever": run.best_ever, "generations": len(run.rows),
        "seed": p.run.seed, "evaluations": run.evaluations, "unstable": int(sum(r["unstable"] for r in run.rows)),
        "wall_s": run.wall(), "final_stage": last["stage"], f"final_{name}": last[name],
        **run.description["summary"], "versions": versions(run.evaluator.spec, run.learner, p.names["learner"]),
    }


def versions(spec, learner, learner_name: str) -> dict:
    """Versions for summary.json, one format: library name -> version.

    Plugins report ``"4.0.1"``, ``"pybullet 3.2.7"`` or ``"cma 4.0, torch 2.5"``; a bare version
    is named after the plugin (the simulator object is cheap: it compiles models lazily).
    """
    simulator = spec.build()
    try:
        engine = simulator.engine_version()
    finally:
        simulator.close()
    out = {"morphdev": __version__, "python": platform.python_version(), "numpy": np.__version__}
    out.update(named_versions(engine, spec.name))
    out.update(named_versions(learner.library_version(), learner_name))
    return out


def named_versions(text: str, default_name: str) -> dict:
    """``"cma 4.0, torch 2.5"`` -> ``{"cma": "4.0", "torch": "2.5"}``; ``"4.0.1"`` -> ``{default_name: "4.0.1"}``."""
    out = {}
    for part in str(text).split(","):
        words = part.split()
        if len(words) == 2:
            out[words[0]] = words[1]
        elif len(words) == 1 and words[0] not in ("none", "unknown"):
            out[default_name] = words[0]
    return out


def core_outputs(individuals: bool = False) -> list:
    """The core's output plugins, registered for every run; with ``individuals``
    individuals.parquet too (:mod:`morphdev.individuals`; registered last, so that a finished
    run's file is merged before summary.json says the run is done)."""
    outputs = [History(), Best(), Checkpoint(), Summary()]
    if individuals:
        from .individuals import IndividualsFile

        outputs.append(IndividualsFile())
    return outputs


def learner_state(learner) -> dict | None:
    """The learner's state, or None for a learner that cannot save one (no resume then)."""
    try:
        return learner.state()
    except NotImplementedError:
        return None
