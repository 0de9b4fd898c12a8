"""A run's directory: history.csv, best.json, summary.json, written so a reader never sees half a file.

One writer per directory: :func:`locked` holds an exclusive ``flock`` on ``.morphdev.lock``
for the run's life and removes the file when the run ends. The kernel drops the lock when
its holder dies (even by ``kill -9``, which leaves the file), so a stale lock never needs
cleaning up. A write that fails (disk full, quota, I/O error) raises
:class:`WriteFailed` naming the file, and leaves the file as it was before the write.
"""
from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import socket
from pathlib import Path
from typing import Any, Iterator, Sequence

try:
    import fcntl
except ImportError:  # Windows: no flock; runs are not locked there
    fcntl = None

LOCK_FILE = ".morphdev.lock"

#: The core's columns of history.csv, the morphology's growth quantity between the first two
#: and the rest (:func:`history_fields`); a learner may add its own after them.
HISTORY_FIELDS = [
    "generation", "stage", "best", "best_ever", "median", "mean", "q25", "q75",
    "evaluations", "unstable", "wall_s",
]


def history_fields(quantity: str, extra: Sequence[str] = ()) -> list[str]:
    """history.csv's columns: :data:`HISTORY_FIELDS` with ``quantity`` (the morphology's growth
    quantity, e.g. ``leg_length_m``) after ``stage``, then ``extra`` (e.g. a learner's)."""
    fields = [*HISTORY_FIELDS[:2], quantity, *HISTORY_FIELDS[2:], *extra]
    clashes = sorted({f for f in fields if fields.count(f) > 1})
    if clashes:
        raise ValueError(f"history.csv columns named twice: {', '.join(clashes)}")
    return fields


class WriteFailed(Exception):
    """Writing a run file failed (``ENOSPC``, ``EDQUOT``, ``EIO`` ...); the file is unchanged."""

    def __init__(self, path: Path, error: OSError):
        self.path, self.error = Path(path), error
        super().__init__(f"cannot write {self.path}: {error.strerror or error}")


class RunDirBusy(Exception):
    """Another process holds the run directory's lock.

    ``str()`` is the one line a command prints; :meth:`advised` words its way out for where
    the directory came from (chosen by the command, or given with ``hydra.run.dir``).
    """

    def __init__(self, path: Path, holder: str):
        self.path, self.holder = Path(path), holder
        super().__init__(self.advised("run elsewhere: give another hydra.run.dir (a sweep: hydra.sweep.dir)"))

    def advised(self, elsewhere: str) -> str:
        """The line, ending with ``elsewhere``: how to run without waiting."""
        return (f"run directory {self.path} is in use by another morphdev process ({self.holder}); "
                f"wait for it to end or stop it, or {elsewhere}")


def write_json(path: Path, data: Any, indent: int | None = 2) -> None:
    """Write JSON atomically (temp file + rename); ``indent=None`` writes it compact.

    On a failed write the temp file is removed (it may hold the last free blocks) and
    :class:`WriteFailed` is raised; ``path`` keeps its previous content.
    """
    write_text(path, encode_json(data, indent))


def encode_json(data: Any, indent: int | None = 2) -> str:
    """``data`` as the text :func:`write_json` writes (``indent=None``: compact)."""
    separators = None if indent is not None else (",", ":")
    # json.dumps, not json.dump: only the one-shot encoder runs in C (json.dump streams through
    # the pure-Python encoder, which is slow for a NEAT checkpoint).
    return json.dumps(data, indent=indent, separators=separators, sort_keys=False, default=_plain) + "\n"


def write_text(path: Path, text: str) -> None:
    """Write ``text`` atomically and durably (temp file, fsync, rename); WriteFailed as :func:`write_json`."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with _replacing(path, tmp):
        with open(tmp, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())


@contextlib.contextmanager
def _replacing(path: Path, tmp: Path) -> Iterator[None]:
    """Write ``tmp`` in the block, then rename it over ``path``; on OSError drop ``tmp``."""
    try:
        yield
        os.replace(tmp, path)
    except OSError as err:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise WriteFailed(path, err) from None


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as plain JSON numbers and lists."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def read_json(path: Path) -> Any:
    """The JSON in ``path`` (OSError, ValueError as ``open`` and ``json`` raise them)."""
    with open(path) as fh:
        return json.load(fh)


# The locks this process holds: run directory -> open lock file. A second flock() on a new
# descriptor would conflict with our own lock, so a process reuses the one it holds.
_held: dict[Path, int] = {}


def lock(path: Path) -> bool:
    """Lock run directory ``path`` (created if missing) for this process; RunDirBusy if taken.

    Returns False if this process held the lock already, True if it took it now. The lock
    file keeps the holder's pid and host, for the message another process gets; the holder
    removes it when it lets go (:func:`unlock`), so a directory with a ``.morphdev.lock`` is
    one a process is running, or one whose process was killed (``kill -9``: the kernel let go
    of the lock, and the next run takes it).
    """
    key = Path(path).resolve()
    if key in _held or fcntl is None:
        return False
    key.mkdir(parents=True, exist_ok=True)
    file = key / LOCK_FILE
    while True:
        fd = os.open(file, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 200, 0).decode(errors="replace").split()
            os.close(fd)
            who = f"pid {holder[0]} on {holder[1]}" if len(holder) >= 2 else "pid unknown"
            raise RunDirBusy(key, who) from None
        if _is_at(fd, file):
            break
        # The holder removed the file as it let go, after this process opened it: the lock
        # taken is on a file no longer there. Lock the one at the path now.
        os.close(fd)
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()} {socket.gethostname()}\n".encode(), 0)
    _held[key] = fd
    return True


def _is_at(fd: int, file: Path) -> bool:
    """Whether the open file ``fd`` is the one at ``file`` (not one removed since it was opened)."""
    try:
        here, there = os.fstat(fd), os.stat(file)
    except OSError:
        return False
    return (here.st_dev, here.st_ino) == (there.st_dev, there.st_ino)


def unlock(path: Path) -> None:
    """Release the lock this process holds on ``path`` and remove its file (no-op if it holds none).

    The file is removed while the lock is held, so no other process can hold a lock on it
    then; one that opened it before and locks it after finds it gone and locks a new one.
    """
    key = Path(path).resolve()
    fd = _held.pop(key, None)
    if fd is not None:
        with contextlib.suppress(OSError):
            os.unlink(key / LOCK_FILE)
        os.close(fd)  # closing the only descriptor releases the flock


@contextlib.contextmanager
def locked(path: Path) -> Iterator[None]:
    """Hold ``path``'s lock in the block (taken now, or kept from earlier in this process);
    let go of it, and remove its file, when the block ends: the run is over."""
    lock(path)
    try:
        yield
    finally:
        unlock(path)


class RunDir:
    """The files of one run. ``history.csv`` gets one row per finished generation."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)

    @property
    def history(self) -> Path:
        return self.path / "history.csv"

    def write_history(self, rows: list[dict], fields: Sequence[str]) -> None:
        """Rewrite the whole history atomically (a few hundred rows: cheap, never torn).

        ``fields`` are the columns (:func:`history_fields`); a row lacking one (a checkpoint
        written before a learner had that column) gets an empty cell.
        """
        tmp = self.history.with_name("history.csv.tmp")
        with _replacing(self.history, tmp):
            with open(tmp, "w", newline="") as fh:
                writer = csv.DictWriter(fh, fieldnames=list(fields))
                writer.writeheader()
                for row in rows:
                    writer.writerow(_cells(row, fields))

    def append_history(self, row: dict, fields: Sequence[str]) -> int:
        """Add one generation's row (after :meth:`write_history` started the file, same ``fields``).

        Returns the file's size before the row, for :meth:`truncate_history`. A failed write
        is cut back off (WriteFailed); a torn last line after a crash is harmless too: resume
        rewrites the file from the checkpoint's rows before it appends again.
        """
        line = io.StringIO(newline="")
        csv.DictWriter(line, fieldnames=list(fields)).writerow(_cells(row, fields))
        data = line.getvalue().encode()
        # Unbuffered: a buffered file would retry the failed bytes when it is closed.
        fd = os.open(self.history, os.O_WRONLY | os.O_APPEND)
        try:
            size = os.fstat(fd).st_size
            try:
                while data:
                    data = data[os.write(fd, data):]
            except OSError as err:
                os.ftruncate(fd, size)  # needs no free block: a full disk can always shrink a file
                raise WriteFailed(self.history, err) from None
        finally:
            os.close(fd)
        return size

    def truncate_history(self, size: int) -> None:
        """Cut history.csv back to ``size`` bytes (a row whose checkpoint could not be saved)."""
        with open(self.history, "r+b") as fh:
            fh.truncate(size)

    def read_history(self) -> list[dict]:
        if not self.history.exists():
            return []
        with open(self.history, newline="") as fh:
            return list(csv.DictReader(fh))

    def write_best(self, data: dict) -> None:
        write_json(self.path / "best.json", data)

    def write_best_text(self, text: str) -> None:
        """best.json from :func:`encode_json`'s text (encoded on the main thread, written by the run's writer)."""
        write_text(self.path / "best.json", text)

    def write_summary(self, data: dict) -> None:
        write_json(self.path / "summary.json", data)


def finished(run: Path) -> bool:
    """A run directory whose summary.json is at least as new as its checkpoint."""
    try:
        return (run / "summary.json").stat().st_mtime >= (run / "checkpoint.json").stat().st_mtime
    except OSError:
        return False


def runs_in(folder: Path) -> list[Path]:
    """The run directories (they hold ``.hydra/``) directly inside ``folder``, in natural order
    (``2`` before ``10``)."""
    try:
        found = [d for d in Path(folder).iterdir() if (d / ".hydra").is_dir()]
    except OSError:
        return []
    return sorted(found, key=lambda d: [int(t) if t.isdigit() else t for t in d.name.replace("_", " ").split()])


def sweep_instead_of_run(path: Path) -> str | None:
    """The line a command that takes one run prints when ``path`` is a sweep (or a folder of
    sweeps) instead: which runs to give. None when ``path`` is not one."""
    path = Path(path)
    if (path / ".hydra").is_dir():
        return None
    runs = runs_in(path)
    if runs:
        named = ", ".join(str(r) for r in runs[:3]) + (" ..." if len(runs) > 3 else "")
        return f"{path}: this is a sweep of {len(runs)} runs, not a run; give one of its runs: {named}"
    sweeps = (sorted(p.parent for p in path.glob("*/multirun.yaml"))
              or sorted(p.parent for p in path.glob("*/*/multirun.yaml")))  # a day's folder, or multirun/
    for sweep in sweeps:
        runs = runs_in(sweep)
        if runs:
            many = len(sweeps) > 1
            return (f"{path}: holds {len(sweeps)} sweep{'s' if many else ''}, not a run; give one of "
                    f"{'their' if many else 'its'} runs, e.g. {runs[0]}")
    return None


def find_unfinished_sweep(root: Path, depth: int, task: list[str], jobs: int) -> tuple[Path, int] | None:
    """The newest sweep directory ``depth`` levels under ``root`` that the same sweep continues.

    That is one whose ``multirun.yaml`` (Hydra's record of the sweep) has the same task
    overrides ``task`` and in which not all ``jobs`` job directories (``0`` .. ``jobs - 1``,
    Hydra's default subdirectories) are finished. Newest is by multirun.yaml's time.
    Returns the directory and how many of its jobs are finished, or None.
    """
    import yaml

    found = []
    for sweep in Path(root).glob("/".join(["*"] * depth)):
        record = sweep / "multirun.yaml"
        try:
            mtime = record.stat().st_mtime
            saved = yaml.safe_load(record.read_text())
            same = saved["hydra"]["overrides"]["task"] == task
        except (OSError, yaml.YAMLError, KeyError, TypeError):
            continue
        done = sum(finished(sweep / str(i)) for i in range(jobs))
        if same and done < jobs:
            found.append((mtime, sweep, done))
    if not found:
        return None
    _, sweep, done = max(found, key=lambda item: item[0])
    return sweep, done


def _cells(row: dict, fields: Sequence[str]) -> dict:
    return {k: _fmt(row.get(k, "")) for k in fields}


def _fmt(value: Any) -> Any:
    # repr-exact floats: a resumed run can be compared byte for byte with a straight one.
    if isinstance(value, float):
        return repr(value)
    return value
