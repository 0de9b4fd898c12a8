"""``python -m morphdev.robustness <sweep dir | run dir> ... [--perturb NAME=OVERRIDE[,OVERRIDE]] [--out FILE.csv]``.

How robust are a study's gaits: every complete run's best controller replayed
(:func:`morphdev.replay.replay`, its own development included) unperturbed and under each
perturbation, a set of config overrides a user names; what is kept is the forward distance
(the front point's +x displacement) as a fraction of the unperturbed replay's. The default
perturbations: the ground's friction with the robot lowered to 0.7 (``morph.friction=0.7``),
the legs 5 mm longer (``morph.segment_length=0.0525``: both vertical segments 2.5 mm
longer), and the two other engines (``sim=pybullet``, ``sim=dart``; open-loop gaits transfer
between engines only as far as their servos and contacts agree). Writes one row per run and
perturbation (CSV): the run, its condition's keys, the perturbation, the distances and the
fraction; the conditions analyzer (``--analyzer conditions``) tabulates it when the file
sits in its output folder as ``robustness.csv``. Progress goes to stderr, one line per run.
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from .exits import fail

#: name -> overrides; the defaults (see the module docstring).
DEFAULT_PERTURBATIONS = {
    "friction 0.7": ["morph.friction=0.7"],
    "legs +5 mm": ["morph.segment_length=0.0525"],
    "on pybullet": ["sim=pybullet"],
    "on dart": ["sim=dart"],
}
FIELDS = ["condition", "run", "perturbation", "overrides", "forward", "unperturbed", "kept", "unstable"]


def run_dirs(sources: list[Path]) -> list[Path]:
    """Every finished run directory (``summary.json`` and ``best.json``) under the sources, in a stable order."""
    found = []
    for source in sources:
        if (source / "summary.json").exists():
            found.append(source)
            continue
        found += sorted((p.parent for p in source.rglob("summary.json") if (p.parent / "best.json").exists()),
                        key=lambda p: [int(x) if x.isdigit() else x for x in p.parts])
    return found


def parse_perturbation(text: str) -> tuple[str, list[str]]:
    """``NAME=key=value[,key=value]`` -> (NAME, overrides)."""
    name, sep, rest = text.partition("=")
    if not sep or not name.strip() or "=" not in rest:
        fail(f"--perturb {text}: give NAME=KEY=VALUE[,KEY=VALUE], e.g. --perturb 'friction 0.5=morph.friction=0.5'")
    return name.strip(), [o.strip() for o in rest.split(",") if o.strip()]


def measure(run_dir: Path, perturbations: dict[str, list[str]], condition: str = "") -> list[dict]:
    """One row per perturbation of ``run_dir``'s best controller (``condition``: its label, if given)."""
    from .replay import replay

    base = replay(run_dir, [], record=False)
    rows = []
    for name, overrides in perturbations.items():
        out = replay(run_dir, overrides, record=False)
        kept = out["forward"] / base["forward"] if base["forward"] > 0 else float("nan")
        rows.append({"condition": condition, "run": str(run_dir), "perturbation": name, "overrides": " ".join(overrides),
                     "forward": out["forward"], "unperturbed": base["forward"], "kept": kept,
                     "unstable": int(out["unstable"])})
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m morphdev.robustness", description=__doc__.split("\n\n")[1])
    parser.add_argument("sources", nargs="+", type=Path, help="sweep directories or run directories")
    parser.add_argument("--perturb", action="append", default=[], metavar="NAME=OVERRIDE[,OVERRIDE]",
                        help="a perturbation (repeatable); default: " + "; ".join(
                            f"{k}: {' '.join(v)}" for k, v in DEFAULT_PERTURBATIONS.items()))
    parser.add_argument("--out", type=Path, default=Path("robustness.csv"), help="the CSV to write (robustness.csv)")
    parser.add_argument("--condition", default="", metavar="NAME",
                        help="the condition of these runs, as the conditions analyzer names it (default: the analyzer "
                             "tells it from the runs it analyzes)")
    parser.add_argument("--append", action="store_true", help="add the rows to --out instead of replacing it")
    args = parser.parse_args(argv)
    perturbations = dict(parse_perturbation(p) for p in args.perturb) or DEFAULT_PERTURBATIONS
    for source in args.sources:
        if not source.exists():
            fail(f"{source}: no such directory")
    runs = run_dirs(args.sources)
    if not runs:
        fail(f"{', '.join(map(str, args.sources))}: no finished run (a directory with summary.json and best.json)")
    rows = []
    for i, run_dir in enumerate(runs, start=1):
        rows += measure(run_dir, perturbations, args.condition)
        kept = ", ".join(f"{r['perturbation']} {r['kept']:.2f}" for r in rows[-len(perturbations):])
        print(f"robustness: {i}/{len(runs)} {run_dir}: kept {kept}", file=sys.stderr, flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    append = args.append and args.out.exists()
    if append:
        with open(args.out, newline="") as f:
            if csv.DictReader(f).fieldnames != FIELDS:
                fail(f"--append: {args.out} is not a robustness table of these columns ({', '.join(FIELDS)})")
    with open(args.out, "a" if append else "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=FIELDS)
        if not append:
            writer.writeheader()
        writer.writerows({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()} for r in rows)
    print(f"robustness: wrote {args.out} ({len(rows)} rows: {len(runs)} runs x {len(perturbations)} perturbations)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
