"""Closed loop against open loop: episodes/s of ``Evaluator.evaluate`` for the same learner
with ``closed_loop`` false and true, on each engine, timed interleaved in one process.

    python -m benchmarks.closed_loop [--episodes 20] [--repeats 3] [--out benchmarks/results.md]

Open loop, the evaluator computes a whole population's joint targets in one call and the
backend runs the episodes from that array; closed loop, every control step reads the
controlled joints' positions and calls the policy in Python, one episode at a time in the
main process. Both go through the ``serial`` evaluator (one core each: the comparison is per
episode, not of parallel evaluators). Timed as this process's CPU time (``time.process_time``,
torch limited to one thread), so that other processes sharing the cores slow the wall clock
but not the ratio; wall-clock rates are shown too. Writes its table into ``results.md``
between the markers below (the rest of the file is left as it is).
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import time
from pathlib import Path

from morphdev.episode import EpisodeConfig
from morphdev.evaluator import SimulatorSpec
from morphdev.learner import input_size
from morphdev.plugins import get_registry

from .report import write_section

BEGIN, END = "<!-- closed-loop-benchmark -->", "<!-- /closed-loop-benchmark -->"
ENGINES = ("mujoco", "pybullet", "dart")
LEARNERS = {"cmaes": {}, "neat": {}}
MODES = ("open", "closed")


def _setup(engine: str, learner: str, closed: bool, episodes: int, seed: int):
    """(evaluator, body, candidates) for one engine, learner and mode."""
    reg = get_registry()
    body = reg.build("morphology", "legged", {"legs": 4}, prefix="morph").body(1.0)
    section = {**LEARNERS[learner], "population": episodes, "closed_loop": closed}
    cfg = reg.config("learner", learner, section, "learner")
    built = reg.entry("learner", learner).factory(
        cfg, n_inputs=input_size(cfg, body.n_controls), n_outputs=body.n_controls, seed=seed)
    spec = SimulatorSpec(engine, {}, dataclasses.asdict(EpisodeConfig()))
    evaluator = reg.build("evaluator", "serial", {}, prefix="evaluator", spec=spec)
    candidates = built.ask()
    assert candidates.open_loop is not closed
    evaluator.evaluate(body, candidates)  # compile the model, warm up
    return evaluator, body, candidates


def measure(engines, learners, episodes: int, repeats: int, seed: int) -> dict:
    """Best-of (CPU episodes/s, wall episodes/s) per (engine, learner, mode), interleaved."""
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # only the cmaes learner needs torch
        pass
    setups = {(e, l, m): _setup(e, l, m == "closed", episodes, seed)
              for e in engines for l in learners for m in MODES}
    best = {key: (0.0, 0.0) for key in setups}
    for _ in range(repeats):
        for key, (evaluator, body, candidates) in setups.items():
            c, w = time.process_time(), time.perf_counter()
            evaluator.evaluate(body, candidates)
            cpu, wall = time.process_time() - c, time.perf_counter() - w
            best[key] = (max(best[key][0], episodes / cpu), max(best[key][1], episodes / wall))
    for evaluator, _, _ in setups.values():
        evaluator.close()
    return best


def render(best: dict, engines, learners, episodes: int, repeats: int, load: tuple, command: str) -> str:
    lines = [BEGIN, "## Closed loop against open loop (quadruped, full growth, `evaluator=serial`, CPU time)", "",
             f"Command: `{command}`. "
             f"{episodes} episodes: the first generation of each learner with `learner.closed_loop` false "
             f"and true (other candidates, so other gaits), best of {repeats} interleaved repeats. "
             f"Load average before / after: {load[0]} / {load[1]}.", "",
             "| engine | learner | open loop, episodes per CPU s | closed loop, episodes per CPU s "
             "| closed / open (CPU) | open / closed, wall episodes/s |",
             "|---|---|---|---|---|---|"]
    for e in engines:
        for l in learners:
            o, c = best[e, l, "open"], best[e, l, "closed"]
            lines.append(f"| {e} | {l} | {o[0]:.1f} | {c[0]:.1f} | {c[0] / o[0]:.2f} | {o[1]:.1f} / {c[1]:.1f} |")
    lines.append(END)
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.closed_loop", description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--engines", nargs="+", default=list(ENGINES), choices=ENGINES)
    parser.add_argument("--learners", nargs="+", default=list(LEARNERS), choices=list(LEARNERS))
    parser.add_argument("--note", default="", help="a sentence on the machine's load, appended to the table's text")
    parser.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    args = parser.parse_args(argv)
    before = " ".join(f"{x:.2f}" for x in os.getloadavg())
    best = measure(args.engines, args.learners, args.episodes, args.repeats, args.seed)
    after = " ".join(f"{x:.2f}" for x in os.getloadavg())
    command = (f"python -m benchmarks.closed_loop --episodes {args.episodes} --repeats {args.repeats}"
               + (f" --engines {' '.join(args.engines)}" if list(args.engines) != list(ENGINES) else "")
               + (f" --learners {' '.join(args.learners)}" if list(args.learners) != list(LEARNERS) else ""))
    section = render(best, args.engines, args.learners, args.episodes, args.repeats, (before, after), command)
    if args.note:
        section = section.replace(f"{after}.", f"{after}. {args.note}", 1)
    print(section)
    write_section(args.out, BEGIN, END, section)


if __name__ == "__main__":
    main()
