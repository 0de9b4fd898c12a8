"""Before/after of the fidelity change on MuJoCo: the earlier robot and servo (compact layout,
PD servo) against the authors' (scene layout, V-REP servo), each also crossed, on the same
random controllers, timed interleaved in one process so that load hits every variant alike.

    python -m benchmarks.servo [--episodes 50] [--repeats 5] [--out benchmarks/results.md]

Writes its table into ``results.md`` between the markers below (the rest of the file is left
as it is). The raw engine (``mujoco.rollout`` on one thread, the default run's path) is
timed, so the numbers are the model's cost alone. Timed as this thread's CPU time
(``time.thread_time``: one thread runs the episodes), so that other processes sharing the
cores slow the wall clock but not the comparison.
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from morphdev.episode import EpisodeConfig
from morphdev.plugins import get_registry

from . import raw as rawmod
from .report import write_section

BEGIN, END = "<!-- servo-benchmark -->", "<!-- /servo-benchmark -->"
VARIANTS = [("compact", "pd"), ("compact", "vrep"), ("scene", "pd"), ("scene", "vrep")]
MORPHS = {"quadruped": 4, "octopod": 8}


def measure(episodes: int, repeats: int, seed: int) -> dict:
    """Best-of episodes/s per (morph, layout, servo), the variants interleaved per repeat."""
    reg = get_registry()
    ep = EpisodeConfig()
    rng = np.random.default_rng(seed)
    setups = {}
    for morph, legs in MORPHS.items():
        unit = rng.uniform(0.0, 1.0, (episodes, ep.control_steps, 4 * legs // 2))
        for layout, servo in VARIANTS:
            body = reg.build("morphology", "legged", {"legs": legs, "layout": layout}, prefix="morph").body(1.0)
            sim = reg.build("simulator", "mujoco", {"servo": servo}, prefix="sim", episode=ep)
            targets = body.targets_from_unit(unit)
            rawmod.mujoco_rollout(sim, body, targets[:2], 1)  # compile and warm up
            setups[morph, layout, servo] = (sim, body, targets)
    best = {key: 0.0 for key in setups}
    for _ in range(repeats):
        for key, (sim, body, targets) in setups.items():
            t = time.thread_time()
            rawmod.mujoco_rollout(sim, body, targets, 1)
            best[key] = max(best[key], len(targets) / (time.thread_time() - t))
    return best


def render(best: dict, episodes: int, repeats: int, load: tuple) -> str:
    lines = [BEGIN, "## Servo and layout: before / after (MuJoCo, raw `mujoco.rollout`, 1 thread, CPU time)", "",
             f"Command: `python -m benchmarks.servo --episodes {episodes} --repeats {repeats}`. "
             f"Full growth, random controllers (the same per robot), best of {repeats} interleaved repeats. "
             f"Load average before / after: {load[0]} / {load[1]}. Before = `morph.layout=compact sim.servo=pd`, "
             "after = the defaults (`scene`, `vrep`); the target: after >= 0.9 x before.", "",
             "| robot | layout | servo | episodes per CPU second | x before |", "|---|---|---|---|---|"]
    for morph in MORPHS:
        before = best[morph, "compact", "pd"]
        for layout, servo in VARIANTS:
            v = best[morph, layout, servo]
            lines.append(f"| {morph} | {layout} | {servo} | {v:.1f} | {v / before:.2f} |")
    lines.append(END)
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.servo", description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    args = parser.parse_args(argv)
    before = " ".join(f"{x:.2f}" for x in os.getloadavg())
    best = measure(args.episodes, args.repeats, args.seed)
    after = " ".join(f"{x:.2f}" for x in os.getloadavg())
    section = render(best, args.episodes, args.repeats, (before, after))
    print(section)
    write_section(args.out, BEGIN, END, section)


if __name__ == "__main__":
    main()
