"""What a run tells its user while it runs: a bar or one line per generation, notes, the done line.

On a terminal the generations advance a tqdm bar (elapsed and time left, the last generation's
numbers beside it); anywhere else (a pipe, a file, a cluster's log) each generation is one
plain line, so that a log reads like a table and a script can follow it. Every line also goes
to the run's log file (Hydra's ``<job name>.log`` in the run directory) when there is one.

The count is of finished generations: the last line of a 4-generation run reads ``gen 4/4``,
while history.csv numbers the generations from 0.
"""
from __future__ import annotations

import logging
import math
import sys
import time
from typing import IO, TYPE_CHECKING

from .hookspecs import hookimpl

if TYPE_CHECKING:
    from .morphology import GrowthQuantity

LOG = logging.getLogger("morphdev.run")
LOG.propagate = False  # the console gets the lines from here directly, not a second time


def duration(seconds: float) -> str:
    """``m:ss`` under an hour, ``h:mm:ss`` from one hour on (seconds rounded)."""
    s = int(round(max(seconds, 0.0)))
    h, rest = divmod(s, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def _grown(row: dict, quantity: GrowthQuantity | None) -> str:
    """The growth quantity's part of a line (``leg 0.1375 m  ``); empty without one."""
    return f"{quantity.text(row[quantity.name])}  " if quantity is not None else ""


def generation_text(row: dict, quantity: GrowthQuantity | None = None) -> str:
    """A generation's numbers, as shown beside the count (``quantity``: the morphology's)."""
    return (f"stage {row['stage']:.3f}  {_grown(row, quantity)}best {row['best']:+.4f}  "
            f"median {row['median']:+.4f}  unstable {row['unstable']}  {row['wall_s']:.2f} s")


def bar_text(row: dict, quantity: GrowthQuantity | None = None) -> str:
    """A generation's numbers beside the bar, the fitness first (a narrow terminal cuts the end)."""
    return (f"best {row['best']:+.4f}  median {row['median']:+.4f}  {_grown(row, quantity)}"
            f"stage {row['stage']:.3f}  unstable {row['unstable']}")


def count_text(done: int, generations: int) -> str:
    """``gen  4/300``: finished generations of all, the count padded to the total's width."""
    return f"gen {done:>{len(str(generations))}}/{generations}"


def _run_log_handlers() -> list[logging.Handler]:
    """The file handlers Hydra gave the root logger for this job (none outside Hydra)."""
    return [h for h in logging.getLogger().handlers if isinstance(h, logging.FileHandler)]


class Progress:
    """The run's output: ``start()`` before the first generation, ``generation(row)`` after
    each, ``note(text)`` for anything else.

    ``enabled=False`` (``progress=false``) drops the generations' lines from the console (notes
    stay); the log file gets every line either way. ``bar=None`` picks the bar when ``stream``
    is a terminal; ``label`` prefixes every console line (a sweep's job number, where several
    jobs share one console); ``quantity`` is the morphology's growth quantity, shown in every
    generation's line.

    A run registers its Progress as a plugin for the run (as pytest its terminal reporter):
    the hooks ``morphdev_run_start`` and ``morphdev_generation_end`` call :meth:`start` and
    :meth:`generation`.
    """

    def __init__(self, generations: int, first: int = 0, *, enabled: bool = True, bar: bool | None = None,
                 label: str = "", stream: IO[str] | None = None, quantity: GrowthQuantity | None = None):
        self.generations, self.first = generations, first
        self.enabled, self.label, self.quantity = enabled, label, quantity
        self.stream = stream if stream is not None else sys.stdout
        self.started = time.perf_counter()
        # A NullHandler where there is no log file: else logging's last resort would print the
        # stop messages on stderr a second time.
        LOG.handlers = _run_log_handlers() or [logging.NullHandler()]
        LOG.setLevel(logging.INFO)
        if bar is None:
            bar = _isatty(self.stream)
        self._want_bar = bool(bar) and self.enabled and first < generations
        self._bar = None

    def start(self) -> None:
        """The generations begin: the clock of elapsed and time left starts, the bar appears."""
        self.started = time.perf_counter()
        if self._want_bar:
            self._bar = self._make_bar()

    @hookimpl
    def morphdev_run_start(self) -> None:
        self.start()

    @hookimpl
    def morphdev_generation_end(self, record: dict) -> None:
        self.generation(record)

    def _make_bar(self):
        import shutil

        from tqdm import tqdm

        # The size asked once, through shutil: a terminal of unknown size (0 x 0, e.g. under
        # `script`) would make tqdm draw nothing; shutil falls back to 80 x 24 there.
        size = shutil.get_terminal_size()
        return tqdm(total=self.generations, initial=self.first, file=self.stream, desc=f"{self.label}gen",
                    unit="gen", ncols=size.columns, nrows=size.lines, leave=True,
                    bar_format="{desc} {n_fmt}/{total_fmt} |{bar:20}| {elapsed} elapsed, {remaining} left{postfix}")

    def elapsed(self) -> float:
        return time.perf_counter() - self.started

    def left(self, done: int) -> float:
        """Seconds left: this session's mean time per generation times the generations to go."""
        ran = done - self.first
        return self.elapsed() / ran * (self.generations - done) if ran > 0 else float("nan")

    def generation(self, row: dict) -> None:
        """Report finished generation ``row['generation']`` (0-based)."""
        done = int(row["generation"]) + 1
        left = self.left(done)
        line = (f"{count_text(done, self.generations)}  {generation_text(row, self.quantity)}  "
                f"elapsed {duration(self.elapsed())}  left {'?' if math.isnan(left) else duration(left)}")
        LOG.info(line)
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.set_postfix_str(bar_text(row, self.quantity), refresh=False)  # shown after a ", "
            self._bar.update(done - self._bar.n)
        else:
            print(f"{self.label}{line}", file=self.stream, flush=True)

    def note(self, text: str, *, error: bool = False) -> None:
        """One line on stdout (``error``: stderr) and in the log."""
        (LOG.warning if error else LOG.info)(text)
        stream = sys.stderr if error else self.stream
        if self._bar is not None:
            self._bar.write(f"{self.label}{text}", file=stream)
            stream.flush()
        else:
            print(f"{self.label}{text}", file=stream, flush=True)

    def end_bar(self) -> None:
        """End the bar (its last state stays on the terminal); later lines are plain."""
        self._want_bar = False
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def close(self) -> None:
        """End the bar and let go of the log file (Hydra closes it with the job)."""
        self.end_bar()
        LOG.handlers = []


def _isatty(stream: IO[str]) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def done_text(summary: dict, run_dir, quantity: GrowthQuantity | None = None) -> str:
    """The last line of a run: generations, evaluations, wall time, the final body, fitness, where.

    ``quantity`` is the morphology's growth quantity (summary key ``final_<name>``).
    """
    wall = summary["wall_s"]
    parts = [f"done: {_plural(summary['generations'], 'generation')}, {summary['evaluations']} evaluations "
             f"in {f'{wall:.1f} s' if wall < 60 else duration(wall)}"]
    final = f"final_{quantity.name}" if quantity is not None else None
    if final in summary:
        parts.append(f"final {quantity.text(summary[final])} at stage {summary['final_stage']:.3f}")
    parts.append(f"best of the last generation {summary['final_best']:+.4f} (best ever {summary['best_ever']:+.4f})")
    parts.append(f"results in {run_dir}")
    return "; ".join(parts)
