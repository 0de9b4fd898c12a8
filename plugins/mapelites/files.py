"""What a MAP-Elites run leaves besides the core's files: the archive as plain arrays.

``archive.npz`` (every elite with its parameters: :meth:`~.learner.MapElitesLearner.archive_arrays`)
is written at every snapshot and after the last generation; ``archives/gen_<g>.npz``, the
same without parameters, every ``learner.snapshot_every`` generations and at the last, for
heatmaps over the generations. Each file is written whole to a temporary name and renamed,
so a stopped run leaves whole files; a resumed run writes the same arrays again.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from morphdev import hookimpl
from morphdev.config import ConfigError

from .learner import ARCHIVE_FILE, SNAPSHOTS


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """``np.savez_compressed`` to ``path`` atomically (temp file, fsync, rename)."""
    from morphdev.rundir import WriteFailed

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise WriteFailed(path, err) from None


def snapshot_path(run_dir: Path, generation: int) -> Path:
    """The snapshot of generation ``generation``."""
    return Path(run_dir) / SNAPSHOTS / f"gen_{generation:05d}.npz"


def read_archive(path: Path) -> dict:
    """An archive file as arrays (``names`` a list, ``architecture`` and ``descriptor`` dicts);
    ConfigError (one line) if it is missing or unreadable."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            data = {k: npz[k] for k in npz.files}
    except (OSError, ValueError) as err:
        raise ConfigError(f"{path}: no readable MAP-Elites archive ({type(err).__name__}); has the run saved "
                          "a snapshot (learner.snapshot_every) or finished?") from None
    data["names"] = [str(n) for n in data["names"]]
    for key in ("architecture", "descriptor"):
        if key in data:
            data[key] = json.loads(str(data[key]))
    return data


def select_cell(data: dict, cell: str) -> int:
    """The row of the elite in ``cell``: pyribs' integer cell index (``17``), a grid archive's
    index per descriptor (``2,0,4,1``), or ``best`` (the elite of the highest objective)."""
    cells = data["cell"]
    if not len(cells):
        raise ConfigError("--cell: the archive is empty")
    text = str(cell).strip()
    if text == "best":
        return int(np.argmax(data["objective"]))
    try:
        parts = [int(p) for p in text.split(",")]
    except ValueError:
        raise ConfigError(f"--cell {cell}: give a cell index (e.g. {int(cells[0])}), one index per descriptor "
                          f"({', '.join(data['names'])}) separated by commas, or best") from None
    if len(parts) > 1:
        if "bins" not in data or len(parts) != len(data["bins"]):
            raise ConfigError(f"--cell {cell}: {len(parts)} indices; this {str(data['archive'])} archive takes "
                              + (f"{len(data['bins'])} ({', '.join(data['names'])})" if "bins" in data else
                                 "one cell index"))
        bins = [int(b) for b in data["bins"]]
        if any(not 0 <= p < b for p, b in zip(parts, bins)):
            raise ConfigError(f"--cell {cell}: indices must be below the cells per descriptor {bins}")
        index = int(np.ravel_multi_index(parts, bins))
    else:
        index = parts[0]
    rows = np.flatnonzero(cells == index)
    if not len(rows):
        raise ConfigError(f"--cell {cell}: cell {index} holds no elite; {len(cells)} cells do, e.g. "
                          f"{', '.join(str(int(c)) for c in cells[:5])} (best: {int(cells[np.argmax(data['objective'])])})")
    return int(rows[0])


class ArchiveFiles:
    """Registered for a MAP-Elites run: writes its snapshots and archive (module docstring)."""

    def __init__(self, learner):
        self.learner = learner

    @hookimpl
    def morphdev_generation_save(self, generation: int, record: dict, run) -> None:
        every = int(self.learner.config.snapshot_every)
        if run.last or (every and generation % every == 0):
            write_npz(snapshot_path(run.path, generation), self.learner.archive_arrays(parameters=False))
            write_npz(Path(run.path) / ARCHIVE_FILE, self.learner.archive_arrays())
