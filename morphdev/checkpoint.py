"""Checkpoints: after every generation, everything needed to continue bit-identically.

Written atomically as JSON (temp file + rename): the learner's state, the global random
generators' states (Python, numpy), the loop's counters and the config's fingerprint.
Nothing is ever unpickled from a run directory. The engines keep no random state between
episodes (each episode starts from the same reset state), so there is none to save there.
"""
from __future__ import annotations

import hashlib
import json
import random
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .config import ConfigError
from .rundir import read_json, write_json

FORMAT = 1
FILE = "checkpoint.json"
# Keys that do not change results: a resumed run may differ in them.
IGNORED_KEYS = ("progress", "resume", "generations", "record")


def fingerprint(config: dict) -> str:
    """A hash of the config parts that decide the results."""
    data = {k: v for k, v in config.items() if k not in IGNORED_KEYS and k != "hydra"}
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
    # Compact: written every generation, read only by resume; indenting it cost ~5x the time.
    write_json(Path(run_dir) / FILE, {"format": FORMAT, **data}, indent=None)


def load(run_dir: Path) -> dict | None:
    """The checkpoint of ``run_dir``, None if there is none; ConfigError if it is unreadable."""
    path = Path(run_dir) / FILE
    if not path.exists():
        return None
    try:
        data = read_json(path)
    except (OSError, ValueError) as err:
        raise ConfigError(f"resume: checkpoint {path} is corrupted ({type(err).__name__}: {err}); "
                          "move it away to start the run afresh") from None
    required = {"format", "fingerprint", "generation", "learner", "rng", "rows"}
    if not isinstance(data, dict) or not required <= set(data) or data["format"] != FORMAT:
        raise ConfigError(f"resume: checkpoint {path} is corrupted or of another format; "
                          "move it away to start the run afresh")
    return data


def check_same_config(data: dict, fp: str, run_dir: Path) -> None:
    if data["fingerprint"] != fp:
        raise ConfigError(f"resume: run directory {run_dir} holds a run of another config; "
                          "choose another directory (hydra.run.dir=...) or the same overrides")


def describe(data: Any) -> str:
    return f"generation {data['generation']}"
