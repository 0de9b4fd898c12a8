"""Growth within the lifetime against a fixed body: episodes/s of ``simulate_batch`` on each
engine, for the same batch with and without a growth plan, timed interleaved in one process.

    python -m benchmarks.lifetime [--episodes N] [--repeats 3] [--engines ...] [--out benchmarks/results.md]

The batch is what ``development=lifetime growth=constant`` hands a backend in a generation:
the quadruped at stage 0 and seeded random controllers (a different gait each), run three
ways on one thread: *fixed*, no plan (the body fixed within the episode, what
``development=schedule growth=constant`` runs); *growing*, a plan whose growth setpoints
ramp from stage 0 to stage 1 during every episode (legs 0.10 to 0.175 m); *held*, a plan
holding the body's own start and setpoints, which gives the fixed body's episodes (bitwise
on MuJoCo and pybullet), so its ratio is the plan's own cost without the growing body's
other physics. The target: growing >= 0.95 x fixed. Timed as this process's CPU time
(``time.process_time``), so that other processes sharing the cores slow the wall clock but
not the ratios. Writes its table into ``results.md`` between the markers below (the rest of
the file is left as it is).
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from morphdev.episode import EpisodeConfig
from morphdev.plugins import get_registry
from morphdev.simulator import GrowthPlan
from morphdev.testing.conformance import stage_plan

from .framework import RandomControllers, targets_of
from .report import write_section
from .run import importable

BEGIN, END = "<!-- lifetime-benchmark -->", "<!-- /lifetime-benchmark -->"
ENGINES = ("mujoco", "pybullet", "dart")
# Episodes per batch: about a quarter of a second of the engine's time.
EPISODES = {"mujoco": 20, "pybullet": 8, "dart": 8}
VARIANTS = ("fixed", "growing", "held")
TARGET = 0.95


def plans(morph, body, episodes: int, steps: int) -> dict[str, GrowthPlan | None]:
    """The three ways to run the batch: no plan, a 0 -> 1 ramp, the body's own start held."""
    held = GrowthPlan(np.tile(body.growth_setpoints, (episodes, 1)),
                      np.tile(body.growth_setpoints, (episodes, steps, 1)), np.full(episodes, body.start_height))
    return {"fixed": None, "growing": stage_plan(morph, body, 0.0, 1.0, steps, episodes), "held": held}


def measure(engines, episodes: int, repeats: int, seed: int) -> dict:
    """Best-of CPU episodes/s per (engine, variant), the variants interleaved per repeat."""
    reg = get_registry()
    ep = EpisodeConfig()
    morph = reg.build("morphology", "legged", {"legs": 4}, prefix="morph")
    body = morph.body(0.0)
    setups = {}
    for engine in engines:
        n = episodes or EPISODES[engine]
        sim = reg.build("simulator", engine, {}, prefix="sim", episode=ep)
        targets = targets_of(body, RandomControllers(n, body.n_controls, seed=seed), ep)
        runs = plans(morph, body, n, ep.control_steps)
        for plan in runs.values():
            sim.simulate_batch(body, targets, growth=plan)  # compile, warm up
        setups[engine] = (sim, targets, runs)
    best = {(e, v): 0.0 for e in engines for v in VARIANTS}
    same = {}
    for _ in range(repeats):
        for engine, (sim, targets, runs) in setups.items():
            ends = {}
            for variant, plan in runs.items():
                t = time.process_time()
                ends[variant] = sim.simulate_batch(body, targets, growth=plan).front_end
                rate = len(targets) / (time.process_time() - t)
                best[engine, variant] = max(best[engine, variant], rate)
            same[engine] = bool(np.array_equal(ends["held"], ends["fixed"]))
    for sim, _, _ in setups.values():
        sim.close()
    return {"best": best, "same": same, "episodes": {e: len(setups[e][1]) for e in engines}}


def render(result: dict, engines, repeats: int, load: tuple, command: str) -> str:
    """The section of results.md: one row per engine."""
    best = result["best"]
    title = "## Growth within the lifetime against a fixed body (quadruped, `simulate_batch`, 1 thread, CPU time)"
    lines = [BEGIN, title,
             "", f"Command: `{command}`. The batch `development=lifetime growth=constant` hands a backend: the "
             "quadruped at stage 0, seeded random controllers; *fixed*: no plan; *growing*: growth setpoints "
             "ramping from stage 0 to 1 within every episode; *held*: a plan holding the body's own start and "
             "setpoints (the fixed body's episodes: held / fixed is the plan's own cost, within the run's "
             "noise). Best of "
             f"{repeats} interleaved repeats. Load average before / after: {load[0]} / {load[1]}. "
             f"Target: growing >= {TARGET} x fixed.", "",
             "| engine | episodes | fixed, episodes per CPU s | growing | held | growing / fixed "
             f"| >= {TARGET} | held / fixed | held = fixed |",
             "|---|---|---|---|---|---|---|---|---|"]
    for e in engines:
        f, g, h = best[e, "fixed"], best[e, "growing"], best[e, "held"]
        verdict = "pass" if g / f >= TARGET else "**miss**"
        lines.append(f"| {e} | {result['episodes'][e]} | {f:.1f} | {g:.1f} | {h:.1f} | {g / f:.2f} | {verdict} "
                     f"| {h / f:.2f} | {'bitwise' if result['same'][e] else 'differs'} |")
    lines.append(END)
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    """``python -m benchmarks.lifetime``: measure, print the table, write it into results.md."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.lifetime", description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=0, help="episodes per batch (0: per engine)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--engines", nargs="+", default=list(ENGINES), choices=ENGINES)
    parser.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    args = parser.parse_args(argv)
    engines = [e for e in args.engines if importable(e)]
    before = " ".join(f"{x:.2f}" for x in os.getloadavg())
    result = measure(engines, args.episodes, args.repeats, args.seed)
    after = " ".join(f"{x:.2f}" for x in os.getloadavg())
    command = (f"python -m benchmarks.lifetime --repeats {args.repeats}"
               + (f" --episodes {args.episodes}" if args.episodes else "")
               + (f" --engines {' '.join(engines)}" if engines != list(ENGINES) else ""))
    section = render(result, engines, args.repeats, (before, after), command)
    print(section)
    write_section(args.out, BEGIN, END, section)


if __name__ == "__main__":
    main()
