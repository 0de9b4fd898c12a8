"""``tracker=tensorboard``: the run as TensorBoard event files in ``<run dir>/<tracker.dir>``.

Written with tensorboardX (event files as TensorBoard writes them, without torch or
TensorFlow); read back on a resume with tensorboard's own ``EventAccumulator``.

- every generation: each history.csv column as a scalar (``fitness/best``, ``body/stage``,
  ``learner/species``, ...), step = the generation;
- once: the config as hparams (every key of the run's config, :func:`morphdev.tracker.run_params`),
  its metrics the fitness scalars, so TensorBoard's HParams tab compares a sweep's runs;
- at the end: the figures as images (``figures/run``, ...) at the last generation, and the
  session's end (status success) when the run finished.

Each session writes its own event file; a resumed run writes
only the generations and scalars the earlier files lack (:class:`morphdev.tracker.Tracker`).
``tensorboard --logdir <run dir>`` shows one run, ``--logdir <sweep dir>`` every job of a sweep.
"""
from __future__ import annotations

import os
import struct
from pathlib import Path

from morphdev.tracker import Tracker, run_params

from .figures import figures

HPARAMS_PLUGIN = "hparams"
SESSION_START = "_hparams_/session_start_info"
# The fitness scalars the HParams tab shows beside each run's config.
HPARAM_METRICS = ("fitness/best_ever", "fitness/best", "fitness/median")


def read_back(logdir: Path) -> tuple[dict[str, int], bool]:
    """What the event files in ``logdir`` hold: per scalar, its last step; and whether the
    config is there as hparams. Read with tensorboard's EventAccumulator, every event kept."""
    from tensorboard.backend.event_processing import event_accumulator as ea

    if not logdir.is_dir():
        return {}, False
    acc = ea.EventAccumulator(str(logdir), size_guidance={ea.SCALARS: 0, ea.IMAGES: 1, ea.TENSORS: 1})
    acc.Reload()
    held = {tag: max(e.step for e in acc.Scalars(tag)) for tag in acc.Tags()[ea.SCALARS]}
    try:
        has_hparams = SESSION_START in acc.PluginTagToContent(HPARAMS_PLUGIN)
    except KeyError:  # no hparams written yet
        has_hparams = False
    return held, has_hparams


def png_summary(tag: str, png: bytes):
    """A TensorBoard image summary holding ``png`` as it is (its size from the PNG header)."""
    from tensorboardX.proto.summary_pb2 import Summary

    width, height = struct.unpack(">II", png[16:24])
    image = Summary.Image(height=height, width=width, colorspace=4, encoded_image_string=png)
    return Summary(value=[Summary.Value(tag=tag, image=image)])


class TensorBoardTracker(Tracker):
    """Event files in ``<run dir>/<config.dir>``, one per session of the run."""

    def open(self, run) -> dict[str, int]:
        from tensorboardX import SummaryWriter

        self.logdir = self.run_dir / self.config.dir
        held, has_hparams = read_back(self.logdir)
        # A file name of its own for each session (TensorBoard's names only carry the second
        # and the host): the process and how many files there are.
        files = len(list(self.logdir.glob("*tfevents*"))) if self.logdir.is_dir() else 0
        self.writer = SummaryWriter(logdir=str(self.logdir), filename_suffix=f".{os.getpid()}.{files}")
        if not has_hparams:
            from tensorboardX.summary import hparams

            exp, ssi, _ = hparams(run_params(run), dict.fromkeys(HPARAM_METRICS, 0.0))
            self.writer.file_writer.add_summary(exp)
            self.writer.file_writer.add_summary(ssi)
            self.writer.flush()
        return held

    def log(self, generation: int, scalars: dict[str, float]) -> None:
        for name, value in scalars.items():
            self.writer.add_scalar(name, value, global_step=generation)
        self.writer.flush()  # a generation on disk as soon as it is tracked

    def finish(self, run, summary: dict | None) -> None:
        try:
            if run.rows:
                last = int(run.rows[-1]["generation"])
                for name, png in figures(run.rows, run.quantity.name, self.run_dir).items():
                    self.writer.file_writer.add_summary(png_summary(f"figures/{Path(name).stem}", png), last)
            if summary is not None:
                from tensorboardX.summary import hparams

                _, _, sei = hparams({}, {})  # the session's end: status success
                self.writer.file_writer.add_summary(sei)
        finally:
            self.writer.close()
