"""The repertoire a run's final body has: every elite of ``archive.npz`` scored again on one body.

An archive's elites keep the objective and descriptors they were scored with, on the body of
their own generation; with growth, an elite of an early generation walked on shorter legs.
What the grown robot can do is the archive those elites make when each is simulated again on
the final body (stage 1 by default): the same descriptor space, each elite placed in the cell
its new episode lands in, the best per cell kept (MAP-Elites' rule, pyribs' archive). For a
run without growth every elite was scored on that body already, and on the run's own engine
the rescored archive is the stored one (the test checks it).

    python -m morphdev_plugins.mapelites.rescore <run or sweep> [...] [--stage 1] [--set sim=dart] [--out rescored.csv]

writes ``rescored.json`` into each run (the QD score, coverage, elites and best objective
before and after, and the fraction of elites scored on another body) and prints one line per
run; ``--out`` gathers the runs' numbers, with their folder, in one CSV, and with runs of more
than one value of ``--by`` (default ``growth.until``) each value's medians are compared with
the first's (two-sided Mann-Whitney U, scipy; A12 > 0.5: the larger), printed and written
beside it (``<out>`` with ``_compared`` before its suffix).
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from .learner import ARCHIVE_FILE

OUTPUT = "rescored.json"


def runs_under(paths: list[Path]) -> list[Path]:
    """Every MAP-Elites run directory (one holding archive.npz) at or under ``paths``, sorted."""
    found: list[Path] = []
    for path in paths:
        if (path / ARCHIVE_FILE).is_file():
            found.append(path)
        else:
            found.extend(sorted(p.parent for p in path.rglob(ARCHIVE_FILE) if p.parent.name != "archives"))
    return found


def rescore(run_dir: Path, stage: float = 1.0, overrides: list[str] | None = None, by: str = "growth.until") -> dict:
    """Every elite of ``run_dir``'s archive simulated again on the body at ``stage``, placed in a
    fresh archive of the same layout; the archive's numbers before (as stored) and after."""
    from morphdev.config import ConfigError
    from morphdev.experiment import build_development, build_learner, plan
    from morphdev.plugins import get_registry
    from morphdev.replay import FixedStage, compose_run_config
    from morphdev_plugins.cmaes.learner import PolicyCandidates
    from morphdev_plugins.cmaes.policy import PolicyBatch

    from .files import read_archive

    data = read_archive(run_dir / ARCHIVE_FILE)
    if "params" not in data or not len(data["cell"]):
        raise ConfigError(f"{run_dir / ARCHIVE_FILE}: no elites with their parameters to score again")
    from omegaconf import OmegaConf

    cfg = compose_run_config(run_dir, list(overrides or []))
    p = plan(cfg)
    registry = get_registry()
    morphology = registry.entry("morphology", p.names["morph"]).factory(p.configs["morph"])
    development = build_development(p, morphology, FixedStage(stage))
    if development.genes:
        raise ConfigError(f"development={p.names['development']} evolves genes the archive does not keep; "
                          "rescore runs of development=schedule")
    learner = build_learner(p, morphology.body(stage).n_controls)
    if learner.arch != data["architecture"]:
        raise ConfigError(f"{run_dir}: the archive's policy {data['architecture']} is not the run config's "
                          f"{learner.arch}")
    params = np.asarray(data["params"], dtype=float)
    candidates = PolicyCandidates(PolicyBatch(learner.arch, params, learner.config.device, learner.config.dtype),
                                  open_loop=not learner.arch["closed_loop"])
    lives = development.lifetimes(int(data["generation"].max()), candidates.size)
    evaluator = registry.entry("evaluator", p.names["evaluator"]).factory(p.configs["evaluator"], spec=p.spec())
    try:
        result = evaluator.evaluate(lives.body, candidates, growth=lives.growth)
    finally:
        evaluator.close()
    described = np.asarray(learner.descriptor.describe(lives.body, result.raw, learner.episode), dtype=float)
    fitness = np.asarray(result.fitness, dtype=float)
    lo, hi = np.array(learner.ranges).T
    measures = np.clip(np.where(np.isfinite(described), described, lo), lo, hi)
    floor = float(learner.config.qd_offset)
    invalid = np.asarray(result.unstable, dtype=bool) | ~np.isfinite(fitness) | ~np.all(np.isfinite(described), axis=1)
    objective = np.where(invalid, floor, fitness)
    archive = learner.archive  # a fresh archive of the run's layout (its cells from the run's seed)
    archive.add(params, objective, measures, generation=np.asarray(data["generation"], dtype=np.int32),
                stage=np.full(len(params), float(stage)))
    after = archive.stats
    before_qd = float(np.sum(np.asarray(data["objective"]) - float(data["qd_offset"])))
    cells = int(np.prod(data["bins"])) if "bins" in data else int(len(data["centroids"]))
    moved = int(np.sum(np.asarray(archive.index_of(measures)) != np.asarray(data["cell"])))
    return {
        "run": str(run_dir), by: OmegaConf.select(cfg, by), "stage": float(stage), "sim": p.names["sim"], "cells": cells,
        "elites_before": int(len(data["cell"])), "elites_after": int(after.num_elites),
        "qd_score_before": before_qd, "qd_score_after": float(after.qd_score),
        "coverage_before": len(data["cell"]) / cells, "coverage_after": float(after.coverage),
        "best_before": float(np.max(data["objective"])),
        "best_after": float("nan") if after.obj_max is None else float(after.obj_max),
        "scored_elsewhere": float(np.mean(np.abs(np.asarray(data["stage"], dtype=float) - stage) > 1e-12)),
        "moved_cell": moved / len(params),
        "objective_changed": float(np.mean(objective != np.asarray(data["objective"]))), "unstable": int(invalid.sum()),
    }


def main(argv: list[str] | None = None) -> int:
    from morphdev.config import ConfigError
    from morphdev.exits import fail

    parser = argparse.ArgumentParser(prog="python -m morphdev_plugins.mapelites.rescore",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("dirs", nargs="+", type=Path, help="MAP-Elites run directories, or sweeps holding them")
    parser.add_argument("--stage", type=float, default=1.0, help="the body's stage to score on (default 1: grown)")
    parser.add_argument("--out", type=Path, help="a CSV of every run's numbers")
    parser.add_argument("--by", default="growth.until", help="the config key that tells the conditions apart")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a config override on top of each run's own, e.g. --set sim=dart (repeatable)")
    args = parser.parse_args(argv)
    overrides = list(args.set)
    if not 0.0 <= args.stage <= 1.0:
        parser.error(f"--stage {args.stage}: a stage is between 0 and 1")
    runs = runs_under(args.dirs)
    if not runs:
        fail(f"no MAP-Elites run (a folder with {ARCHIVE_FILE}) under {', '.join(map(str, args.dirs))}")
    rows = []
    for run in runs:
        try:
            row = rescore(run, args.stage, overrides, args.by)
        except ConfigError as err:
            fail(str(err))
        (run / OUTPUT).write_text(json.dumps(row, indent=2) + "\n")
        rows.append(row)
        print(f"{run}: QD score {row['qd_score_before']:.1f} -> {row['qd_score_after']:.1f}, coverage "
              f"{row['coverage_before']:.3f} -> {row['coverage_after']:.3f}, best {row['best_before']:.3f} -> "
              f"{row['best_after']:.3f} m ({row['scored_elsewhere']:.0%} of elites scored on another body)")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with open(args.out, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        print(f"rescore: wrote {args.out}")
        compared = compare(rows, args.by)
        if compared:
            path = args.out.with_name(f"{args.out.stem}_compared{args.out.suffix}")
            with open(path, "w", newline="") as fh:
                writer = csv.DictWriter(fh, fieldnames=list(compared[0]))
                writer.writeheader()
                writer.writerows(compared)
            for c in compared:
                print(f"{args.by}={c[args.by]} vs {c['against']}: {c['value']} median {c['median']:.4g} vs "
                      f"{c['median_against']:.4g}, U = {c['u']:g}, p = {c['p']:.3g}, A12 = {c['a12']:.2f}")
            print(f"rescore: wrote {path}")
    return 0


COMPARED = ("qd_score_after", "coverage_after", "best_after", "qd_score_before", "coverage_before", "best_before")


def compare(rows: list[dict], by: str) -> list[dict]:
    """Each value of ``by`` after the first (in order of appearance, sorted) against the first, for
    every number of :data:`COMPARED`: medians, Mann-Whitney U, two-sided p, A12; [] for one value."""
    from scipy.stats import mannwhitneyu

    values = sorted({r[by] for r in rows}, key=lambda v: (str(type(v)), v))
    if len(values) < 2:
        return []
    first = [r for r in rows if r[by] == values[0]]
    out = []
    for value in values[1:]:
        group = [r for r in rows if r[by] == value]
        for key in COMPARED:
            a, b = [float(r[key]) for r in group], [float(r[key]) for r in first]
            test = mannwhitneyu(a, b, alternative="two-sided")
            out.append({by: value, "against": values[0], "value": key, "n": len(a), "n_against": len(b),
                        "median": float(np.median(a)), "median_against": float(np.median(b)),
                        "u": float(test.statistic), "p": float(test.pvalue),
                        "a12": float(test.statistic) / (len(a) * len(b))})
    return out


if __name__ == "__main__":
    sys.exit(main())
