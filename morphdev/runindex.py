"""Where this user's unfinished runs are, so that a command finds one it did not start in.

The same command continues its newest unfinished run under ``outputs/`` of the working
directory it runs in (:mod:`morphdev.resume`); a run started from another directory, or of
the same config with other ``generations=``, is not that command's, and a new run starts.
So that the user hears of the one that exists, every single run notes itself here while it
is unfinished: a small JSON file per run directory (its absolute path, the config's
fingerprint, its ``generations``) in ``$MORPHDEV_STATE_DIR/unfinished`` (default
``$XDG_STATE_HOME/morphdev``, else ``~/.local/state/morphdev``), removed when the run ends.
Nothing here decides what a run does; a file that cannot be written is skipped, and an
entry whose run has finished or gone is dropped when it is read.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
from pathlib import Path

STATE_ENV = "MORPHDEV_STATE_DIR"


def state_dir() -> Path:
    """The folder of morphdev's per-user state."""
    given = os.environ.get(STATE_ENV)
    if given:
        return Path(given)
    base = os.environ.get("XDG_STATE_HOME") or str(Path.home() / ".local" / "state")
    return Path(base) / "morphdev"


def _entry(run_dir: Path) -> Path:
    key = hashlib.sha256(str(Path(run_dir).resolve()).encode()).hexdigest()[:20]
    return state_dir() / "unfinished" / f"{key}.json"


def note_unfinished(run_dir: Path, fingerprint: str, generations: int) -> None:
    """Note ``run_dir`` as a run of config ``fingerprint`` that is not finished yet."""
    entry = _entry(run_dir)
    data = {"dir": str(Path(run_dir).resolve()), "fingerprint": fingerprint, "generations": int(generations)}
    with contextlib.suppress(OSError):
        entry.parent.mkdir(parents=True, exist_ok=True)
        tmp = entry.with_name(f".{entry.name}.{os.getpid()}")
        tmp.write_text(json.dumps(data) + "\n")
        os.replace(tmp, entry)


def note_finished(run_dir: Path) -> None:
    """``run_dir``'s run has ended: no longer unfinished."""
    with contextlib.suppress(OSError):
        _entry(run_dir).unlink()


def unfinished(fingerprint: str | None) -> list[dict]:
    """The noted runs of config ``fingerprint`` (None: of any config) that are still
    unfinished, newest checkpoint first: ``{"dir": Path, "generations": n}``. Entries of
    finished or removed runs are dropped."""
    from . import checkpoint
    from .rundir import finished

    folder = state_dir() / "unfinished"
    try:
        entries = list(folder.glob("*.json"))
    except OSError:
        return []
    found = []
    for entry in entries:
        try:
            data = json.loads(entry.read_text())
            run = Path(data["dir"])
        except (OSError, ValueError, KeyError, TypeError):
            continue  # being written, or not ours to read
        if not run.is_dir():
            with contextlib.suppress(OSError):
                entry.unlink()  # the run directory is gone
            continue
        try:
            saved = (run / checkpoint.FILE).stat().st_mtime
        except OSError:
            continue  # no generation saved yet: nothing to continue
        if finished(run):
            with contextlib.suppress(OSError):
                entry.unlink()
            continue
        if fingerprint is None or data.get("fingerprint") == fingerprint:
            found.append((saved, {"dir": run, "generations": data.get("generations")}))
    return [item for _, item in sorted(found, key=lambda x: -x[0])]


def unfinished_all() -> list[dict]:
    """Every noted unfinished run, of any config (:func:`unfinished`)."""
    return unfinished(None)
