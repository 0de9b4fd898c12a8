"""Run a joint-target sequence written elsewhere on any robot and engine, and score it.

The file is a CSV: a header row naming the control columns (``leg0l_swing``, ``leg0l_lift``,
... as ``Body.controlled`` names them, docs/morphology.md; any order, every control exactly
once) and one row per control step, in radians. It must have ``episode.control_steps``
rows (30 by default): give ``episode.control_steps=N`` for another length.
"""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from .exits import fail
from .config import ConfigError


def read_targets(path: Path, names: list[str]) -> np.ndarray:
    """Targets [rows, len(names)] from ``path``, columns put into ``names`` order."""
    try:
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
    except OSError as err:
        fail(f"{path}: cannot read it ({err.strerror or type(err).__name__})")
    if not rows:
        fail(f"{path}: empty; it needs a header row of control names and a row per control step")
    header = [h.strip() for h in rows[0]]
    missing = [n for n in names if n not in header]
    unknown = [h for h in header if h not in names]
    if missing or unknown or len(set(header)) != len(header):
        fail(f"{path}: the header must name each control once: missing {missing or 'none'}, "
             f"unknown {unknown or 'none'} (the controls, in order: {', '.join(names)})")
    order = [header.index(n) for n in names]
    data = []
    for line, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(header):
            fail(f"{path}: row {line} has {len(row)} number{'s' if len(row) != 1 else ''}; every row needs "
                 f"{len(header)}, one per column of the header (radians)")
        try:
            data.append([float(row[i]) for i in order])
        except ValueError:
            bad = next(i for i in order if not _is_number(row[i]))
            fail(f"{path}: row {line}, column {header[bad]}: {row[bad].strip()!r} is not a number (radians)")
    data = np.array(data, dtype=float)
    if data.size == 0 or not np.all(np.isfinite(data)):
        fail(f"{path}: needs at least one row of finite numbers (radians)")
    return data


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def replay_targets(path: Path, overrides: list[str], stage: float, capture: bool = False) -> dict:
    """Simulate the target file on the composed config; return fitness and displacement
    (``capture``: and the episode's body and trajectory, ``episode``, to draw it)."""
    from .episode import fitness_from
    from .experiment import plan
    from .plugins import get_registry
    from .replay import compose_config

    cfg = compose_config(overrides)
    try:
        p = plan(cfg)
    except ConfigError as err:
        fail(str(err))
    registry = get_registry()
    body = registry.entry("morphology", p.names["morph"]).factory(p.configs["morph"]).body(stage)
    targets = read_targets(path, [j.name for j in body.controlled])
    steps = p.run.episode.control_steps
    if len(targets) != steps:
        fail(f"{path}: {len(targets)} rows, the episode has {steps} control steps "
             f"(give episode.control_steps={len(targets)} to run the whole file)")
    sim = p.spec().build()
    try:
        raw = sim.simulate_batch(body, targets[None])
        episode = (body, sim.trajectory(body, targets)) if capture else None
    finally:
        sim.close()
    fitness, unstable = fitness_from(raw.front_start, raw.front_end, raw.unstable, p.run.episode, body.front_x0)
    return {"fitness": float(fitness[0]), "fitness_kind": p.run.episode.fitness,
            "forward": float(raw.front_end[0, 0] - raw.front_start[0, 0]), "unstable": bool(unstable[0]),
            "sim": p.names["sim"], "morph": body.name, "stage": stage, "episode": episode}
