"""A run's directory: history.csv, best.json, summary.json, written so a reader never sees half a file."""
from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any, Sequence

#: The core's columns of history.csv; a learner may add its own after them (:func:`history_fields`).
HISTORY_FIELDS = [
    "generation", "stage", "leg_length_m", "best", "best_ever", "median", "mean", "q25", "q75",
    "evaluations", "unstable", "wall_s",
]


def history_fields(extra: Sequence[str] = ()) -> list[str]:
    """history.csv's columns: :data:`HISTORY_FIELDS`, then ``extra`` (e.g. a learner's)."""
    fields = [*HISTORY_FIELDS, *extra]
    clashes = sorted({f for f in fields if fields.count(f) > 1})
    if clashes:
        raise ValueError(f"history.csv columns named twice: {', '.join(clashes)}")
    return fields


def write_json(path: Path, data: Any, indent: int | None = 2) -> None:
    """Write JSON atomically (temp file + rename); ``indent=None`` writes it compact."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    separators = None if indent is not None else (",", ":")
    # json.dumps, not json.dump: only the one-shot encoder runs in C (json.dump streams through
    # the pure-Python encoder, ~100 ms a generation for a NEAT checkpoint).
    text = json.dumps(data, indent=indent, separators=separators, sort_keys=False, default=_plain)
    with open(tmp, "w") as fh:
        fh.write(text)
        fh.write("\n")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as plain JSON numbers and lists."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def read_json(path: Path) -> Any:
    with open(path) as fh:
        return json.load(fh)


class RunDir:
    """The files of one run. ``history.csv`` gets one row per finished generation."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)

    @property
    def history(self) -> Path:
        return self.path / "history.csv"

    def write_history(self, rows: list[dict], fields: Sequence[str] = HISTORY_FIELDS) -> None:
        """Rewrite the whole history atomically (a few hundred rows: cheap, never torn).

        ``fields`` are the columns (:func:`history_fields`); a row lacking one (a checkpoint
        written before a learner had that column) gets an empty cell.
        """
        tmp = self.history.with_name("history.csv.tmp")
        with open(tmp, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(fields))
            writer.writeheader()
            for row in rows:
                writer.writerow(_cells(row, fields))
        os.replace(tmp, self.history)

    def append_history(self, row: dict, fields: Sequence[str] = HISTORY_FIELDS) -> None:
        """Add one generation's row (after :meth:`write_history` started the file, same ``fields``).

        A torn last line after a crash is harmless: resume rewrites the file from the
        checkpoint's rows before it appends again.
        """
        with open(self.history, "a", newline="") as fh:
            csv.DictWriter(fh, fieldnames=list(fields)).writerow(_cells(row, fields))

    def read_history(self) -> list[dict]:
        if not self.history.exists():
            return []
        with open(self.history, newline="") as fh:
            return list(csv.DictReader(fh))

    def write_best(self, data: dict) -> None:
        write_json(self.path / "best.json", data)

    def write_summary(self, data: dict) -> None:
        write_json(self.path / "summary.json", data)


def _cells(row: dict, fields: Sequence[str]) -> dict:
    return {k: _fmt(row.get(k, "")) for k in fields}


def _fmt(value: Any) -> Any:
    # repr-exact floats: a resumed run can be compared byte for byte with a straight one.
    if isinstance(value, float):
        return repr(value)
    return value
