"""The cost of each likeness setting of ``+experiment=paper``, engine by engine: the preset as
every committed result ran it, then each setting it gained, on the same random controllers,
timed interleaved in one process so that load hits every variant alike.

    python -m benchmarks.likeness_cost [--engines ...] [--episodes 40] [--repeats 3] [--out benchmarks/results.md]

Variants (``+experiment=paper growth=none morph=<robot> sim=<engine>`` and):

- *before*: ``episode.preroll_steps=0 sim.inertia=auto``, the preset of the committed results;
- *inertia given*: ``episode.preroll_steps=0`` (the scenes' moments as given: only MuJoCo's
  model changes, the other engines' auto is given);
- *now*: the preset as it is (the moments as given and the authors' 10-step preroll).

Each variant runs ``simulate_batch`` on one thread (MuJoCo: ``mujoco.rollout``) for the same
``--episodes`` random controllers of the grown robot; the best of ``--repeats`` interleaved
repeats, as episodes per second of this thread's CPU time (``time.thread_time``), so other
processes slow the wall clock but not the comparison. The whole-run benchmark
(``benchmarks.whole_run``) runs the evolution itself, whose gaits differ between variants;
this one holds the gaits fixed. Writes its table into ``results.md`` between the markers
below (the rest of the file is left as it is).
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from .gaits import ENGINES, MORPH_ORDER, available, build
from .report import write_section

BEGIN, END = "<!-- likeness-cost-benchmark -->", "<!-- /likeness-cost-benchmark -->"
VARIANTS = {"before": ["episode.preroll_steps=0", "sim.inertia=auto"],
            "inertia given": ["episode.preroll_steps=0"],
            "now": []}


def measure(engines, episodes: int, repeats: int, seed: int) -> dict:
    """Best-of episodes per CPU second per (engine, robot, variant), interleaved per repeat."""
    rng = np.random.default_rng(seed)
    setups = {}
    for engine in engines:
        for morph in MORPH_ORDER:
            unit = None
            for name, extra in VARIANTS.items():
                _, body, sim = build(["+experiment=paper", "growth=none", f"morph={morph}", f"sim={engine}", *extra])
                if unit is None:
                    unit = rng.uniform(0.0, 1.0, (episodes, sim.episode.control_steps, body.n_controls))
                targets = body.targets_from_unit(unit)
                sim.simulate_batch(body, targets[:1])  # compile and warm up
                setups[engine, morph, name] = (sim, body, targets)
    best = dict.fromkeys(setups, 0.0)
    for _ in range(repeats):
        for key, (sim, body, targets) in setups.items():
            t = time.thread_time()
            sim.simulate_batch(body, targets, threads=1)
            best[key] = max(best[key], len(targets) / (time.thread_time() - t))
    for sim, _, _ in setups.values():
        sim.close()
    return best


def render(best: dict, engines, command: str, episodes: int, repeats: int, load: tuple) -> str:
    """The section of results.md: per engine and robot, each variant's rate and its ratio to before."""
    lines = [BEGIN, "## The likeness settings of `+experiment=paper`: their cost (CPU time, fixed controllers)", "",
             f"Command: `{command}`. The grown robot, {episodes} random controllers per robot (the same for every "
             f"variant), `simulate_batch` on one thread, best of {repeats} interleaved repeats, episodes per CPU "
             f"second. Load average before / after: {load[0]} / {load[1]}. *before* = `episode.preroll_steps=0 "
             "sim.inertia=auto` (the preset of every committed result), *inertia given* = `episode.preroll_steps=0`, "
             "*now* = the preset (the scenes' moments as given, the authors' 10-step preroll); the default for "
             "`+experiment=paper` may cost at most 25 % (now >= 0.8 x before).", "",
             "| engine | robot | before | inertia given | x before | now | x before |", "|---|---|---|---|---|---|---|"]
    for engine in engines:
        for morph in MORPH_ORDER:
            b, g, n = (best[engine, morph, v] for v in VARIANTS)
            lines.append(f"| {engine} | {morph} | {b:.1f} | {g:.1f} | {g / b:.2f} | {n:.1f} | {n / b:.2f} |")
    lines.append(END)
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    """``python -m benchmarks.likeness_cost``: measure, print the table, write it into results.md."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.likeness_cost", description=__doc__.splitlines()[0])
    parser.add_argument("--engines", nargs="+", default=list(ENGINES), choices=ENGINES)
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    args = parser.parse_args(argv)
    if args.episodes < 1 or args.repeats < 1:
        parser.error("--episodes and --repeats: at least 1")
    engines, skipped = available(args.engines)
    for engine, why in skipped.items():
        print(f"skipped {engine}: {why}")
    before = " ".join(f"{x:.2f}" for x in os.getloadavg())
    best = measure(engines, args.episodes, args.repeats, args.seed)
    after = " ".join(f"{x:.2f}" for x in os.getloadavg())
    command = ("python -m benchmarks.likeness_cost"
               + (f" --engines {' '.join(args.engines)}" if list(args.engines) != list(ENGINES) else "")
               + (f" --episodes {args.episodes}" if args.episodes != 40 else "")
               + (f" --repeats {args.repeats}" if args.repeats != 3 else ""))
    section = render(best, engines, command, args.episodes, args.repeats, (before, after))
    print(section)
    write_section(args.out, BEGIN, END, section)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
