"""Checkpoints: after every generation, everything needed to continue bit-identically.

Written atomically as JSON (temp file + rename): the learner's state, the global random
generators' states (Python, numpy), the loop's counters and the config's fingerprint.
Nothing is ever unpickled from a run directory. The engines keep no random state between
episodes (each episode starts from the same reset state), so there is none to save there.
"""
from __future__ import annotations

import csv
import hashlib
import json
import random
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .config import ConfigError
from .rundir import encode_json, read_json, write_text

FORMAT = 1
FILE = "checkpoint.json"
# Keys that do not change results: a resumed run may differ in them.
IGNORED_KEYS = ("progress", "resume", "generations", "record", "tracker", "individuals")


# Keys a preset set later than a run may have been made (``+experiment=paper``: the authors'
# preroll, the scenes' moments as given), with the value a run without the key had. Composing a
# run again from its saved overrides would give it the preset's new value; :func:`own_values`
# gives the overrides that keep the run's own (replay and resume use them).
EARLIER_VALUES = {"episode.preroll_steps": 0, "sim.inertia": "auto"}


def own_values(run_dir: Path) -> dict[str, Any]:
    """The run's own value of each :data:`EARLIER_VALUES` key, from its ``.hydra/config.yaml``
    (the earlier value where the key is absent); {} if that file is unreadable."""
    import yaml

    try:
        saved = yaml.safe_load((Path(run_dir) / ".hydra" / "config.yaml").read_text()) or {}
    except (OSError, ValueError):
        return {}
    out = {}
    for key, earlier in EARLIER_VALUES.items():
        node: Any = saved
        for part in key.split("."):
            node = node.get(part, earlier) if isinstance(node, dict) else earlier
        out[key] = node
    return out


def fingerprint(config: dict) -> str:
    """A hash of the config parts that decide the results."""
    data = {k: v for k, v in config.items() if k not in IGNORED_KEYS and k != "hydra"}
    # The paper's development, named or not (a config composed before developments were a
    # group): the same results, so the same fingerprint, and such runs still resume.
    if data.get("development") == {"name": "schedule"}:
        del data["development"]
    # Likewise an episode without a preroll, named or not, one in which a fall changes nothing
    # (episode.fall=none: its other fall_* keys decide nothing either), and a backend that takes
    # the links' moments its own way (sim.inertia=auto), named or not.
    if isinstance(data.get("episode"), dict) and data["episode"].get("preroll_steps", 0) == 0:
        data["episode"] = {k: v for k, v in data["episode"].items() if k != "preroll_steps"}
    if isinstance(data.get("episode"), dict) and data["episode"].get("fall", "none") == "none":
        data["episode"] = {k: v for k, v in data["episode"].items() if not str(k).startswith("fall")}
    if isinstance(data.get("sim"), dict) and data["sim"].get("inertia", "auto") == "auto":
        data["sim"] = {k: v for k, v in data["sim"].items() if k != "inertia"}
    # Nor do a learner's development_* keys (how it mutates development genes) decide anything
    # under the paper's development, which has no genes: left out there, so that runs made
    # before the learners had those keys keep their fingerprint.
    if "development" not in data and isinstance(data.get("learner"), dict):
        data["learner"] = {k: v for k, v in data["learner"].items() if not str(k).startswith("development_")}
    text = json.dumps(data, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def rng_state() -> dict:
    """Python's, numpy's and (if a plugin loaded it) torch's global generator states, as JSON.

    torch is never imported here (the core stays engine- and library-free); a plugin that
    uses it has imported it already.
    """
    version, internal, gauss = random.getstate()
    name, keys, pos, has_gauss, cached = np.random.get_state()
    state = {
        "python": [version, list(internal), gauss],
        "numpy": [name, keys.tolist(), int(pos), int(has_gauss), float(cached)],
    }
    torch = sys.modules.get("torch")
    if torch is not None:
        state["torch"] = torch.get_rng_state().tolist()
    return state


def set_rng_state(state: dict) -> None:
    version, internal, gauss = state["python"]
    random.setstate((version, tuple(internal), gauss))
    name, keys, pos, has_gauss, cached = state["numpy"]
    np.random.set_state((name, np.array(keys, dtype=np.uint32), pos, has_gauss, cached))
    torch = sys.modules.get("torch")
    if torch is not None and "torch" in state:
        torch.set_rng_state(torch.tensor(state["torch"], dtype=torch.uint8))


def save(run_dir: Path, data: dict) -> None:
    """Write ``data`` (with the format number) as the run's checkpoint; WriteFailed leaves the old one."""
    write(run_dir, encode(data))


def encode(data: dict) -> str:
    """The checkpoint file's text for ``data``: a snapshot that later changes to ``data`` cannot reach."""
    # Compact: written every generation, read only by resume; indenting it cost ~5x the time.
    return encode_json({"format": FORMAT, **data}, indent=None)


def write(run_dir: Path, text: str) -> None:
    """Write :func:`encode`'s text as the run's checkpoint; WriteFailed leaves the old one."""
    write_text(Path(run_dir) / FILE, text)


def load(run_dir: Path) -> dict | None:
    """The checkpoint of ``run_dir``, None if there is none; ConfigError (one line) if it is unreadable."""
    path = Path(run_dir) / FILE
    if not path.exists():
        return None
    afresh = "move it away to start the run afresh, or choose another hydra.run.dir"
    try:
        data = read_json(path)
    except (OSError, ValueError) as err:
        raise ConfigError(f"resume: checkpoint {path} is corrupted ({type(err).__name__}: {err}); {afresh}") from None
    if not isinstance(data, dict) or "format" not in data:
        raise ConfigError(f"resume: {path} is corrupted (not a morphdev checkpoint); {afresh}")
    if data["format"] != FORMAT:
        from . import __version__

        raise ConfigError(f"resume: checkpoint {path} is of format {data['format']!r}, morphdev {__version__} "
                          f"reads format {FORMAT}: continue it with the morphdev that wrote it, or {afresh}")
    missing = sorted({"fingerprint", "generation", "learner", "rng", "rows"} - set(data))
    if missing:
        raise ConfigError(f"resume: checkpoint {path} is corrupted (no {', '.join(missing)}); {afresh}")
    g, rows = data["generation"], data["rows"]
    if not isinstance(g, int) or not isinstance(rows, list) or len(rows) != g + 1:
        raise ConfigError(f"resume: checkpoint {path} is corrupted (generation {g!r} with "
                          f"{len(rows) if isinstance(rows, list) else 'no'} rows); {afresh}")
    return data


def check_same_config(data: dict, fp: str, run_dir: Path) -> None:
    """ConfigError if the checkpoint was written by another config (fingerprint ``fp``)."""
    if data["fingerprint"] != fp:
        raise ConfigError(f"resume: run directory {run_dir} holds a run of another config; "
                          "choose another directory (hydra.run.dir=...) or the same overrides")


def inspect(run_dir: Path, fp: str) -> dict | None:
    """The checkpoint a run in ``run_dir`` with fingerprint ``fp`` resumes from (None: a new run).

    ConfigError (one line naming the file and what to do) for an unreadable checkpoint, one
    of another config, or a history.csv, best.json or summary.json that is not what a run writes: resume
    refuses before anything is written, so nothing of the directory is overwritten.
    """
    data = load(run_dir)
    if data is None:
        return None
    check_same_config(data, fp, run_dir)
    _check_history(Path(run_dir) / "history.csv")
    rebuilt = "move it away and run again: it is rebuilt from checkpoint.json"
    _check_json(Path(run_dir) / "best.json", rebuilt if data.get("best") is not None else
                "restore it from a copy (this checkpoint cannot rebuild it), or start afresh in another directory")
    _check_json(Path(run_dir) / "summary.json", "move it away and run again: it is rewritten from checkpoint.json")
    return data


def _check_json(path: Path, fix: str) -> None:
    if not path.exists():
        return
    try:
        if not isinstance(read_json(path), dict):
            raise ValueError("not a JSON object")
    except (OSError, ValueError) as err:
        raise ConfigError(f"resume: {path} is not JSON ({err}); {fix}") from None


def _check_history(path: Path) -> None:
    """Every complete line must be a row (same cells as the header, an integer generation).

    A last line without its line end is a write cut short by a crash: resume rewrites the
    file from the checkpoint, so that one is expected, not corrupt.
    """
    if not path.exists():
        return
    fix = "move history.csv away and run again: resume rebuilds it from checkpoint.json"
    try:
        text = path.read_text()
    except (OSError, ValueError) as err:
        raise ConfigError(f"resume: {path} is unreadable ({type(err).__name__}); {fix}") from None
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines.pop()
    if not lines:
        return
    header = next(csv.reader([lines[0]]))
    if not header or header[0] != "generation":
        raise ConfigError(f"resume: {path} line 1 is not history.csv's header; {fix}")
    for n, line in enumerate(lines[1:], start=2):
        cells = next(csv.reader([line]), [])
        if len(cells) != len(header) or not cells[0].isdigit():
            shown = line.strip()[:40]
            raise ConfigError(f"resume: {path} line {n} is not a row of a run ({shown!r}); {fix}")


def describe(data: Any) -> str:
    return f"generation {data['generation']}"


_FINGERPRINT = re.compile(r'"fingerprint":\s*"([0-9a-f]+)"')


def find_unfinished(root: Path, depth: int, fp: str, generations: int | None) -> tuple[Path, dict] | None:
    """The newest run directory ``depth`` levels under ``root`` that the same command continues.

    That is one whose checkpoint has fingerprint ``fp`` (the same config), whose own config
    asked for the same ``generations`` (None: any), whose learner state can be restored, and that is not
    finished: its last checkpoint is newer than its summary.json, or it has none. Newest is
    by the checkpoint's time. Directories that cannot be read are not this command's: skipped.
    Returns the directory and its checkpoint, or None.
    """
    found = []
    for run in Path(root).glob("/".join(["*"] * depth)):
        ckpt, summary = run / FILE, run / "summary.json"
        try:
            mtime = ckpt.stat().st_mtime
            if summary.exists() and summary.stat().st_mtime >= mtime:
                continue  # finished, and not continued since
            with open(ckpt) as fh:  # the fingerprint is near the start: no need to parse a big file
                head = _FINGERPRINT.search(fh.read(512))
            if head is None or head.group(1) != fp or (generations is not None
                                                        and configured_generations(run) != generations):
                continue
            data = load(run)
        except (OSError, ValueError, ConfigError):
            continue
        if data is not None and data["fingerprint"] == fp and data["learner"] is not None:
            found.append((mtime, run, data))
    if not found:
        return None
    _, run, data = max(found, key=lambda item: item[0])
    return run, data


def configured_generations(run: Path) -> int | None:
    """``generations`` of the run's saved config (``.hydra/config.yaml``), None if unreadable."""
    import yaml

    try:
        saved = yaml.safe_load((run / ".hydra" / "config.yaml").read_text())
    except (OSError, yaml.YAMLError):
        return None
    return saved.get("generations") if isinstance(saved, dict) else None
