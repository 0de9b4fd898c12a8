"""Measure the DART backend: episodes/s per collision detector, and thread scaling.

    python -m morphdev_plugins.dart.bench                      # detectors, quadruped + octopod
    python -m morphdev_plugins.dart.bench --legs 4 --threads 1,2

Each morphology runs at extension 0 and fully grown, over a fixed mix of controllers
(standing still, the trot of :mod:`morphdev.testing.gaits`, random targets): an episode's
cost depends on its contacts, and a standing robot has the most. The detectors run the same
episodes in turn. Short by default (a shared machine); numbers vary with the load.
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np

from morphdev.episode import EpisodeConfig
from morphdev.plugins import get_registry
from morphdev.testing.gaits import trot

from .config import DartConfig
from .simulator import DartSimulator


def controller_mix(body, steps: int, random: int, seed: int = 5) -> np.ndarray:
    """Standing, the forward trot and ``random`` uniform-random episodes: [P, steps, A]."""
    rng = np.random.default_rng(seed)
    return np.concatenate([
        np.zeros((1, steps, body.n_controls)),
        trot(body, steps)[None],
        body.targets_from_unit(rng.random((random, steps, body.n_controls))),
    ])


def measure(legs: int, detectors: list[str], threads: list[int], random: int) -> list[dict]:
    """Rows {legs, detector, threads, episodes_per_s, fitness} over stages 0 and 1."""
    ep = EpisodeConfig()
    morph = get_registry().build("morphology", "legged", {"legs": legs})
    rows = []
    for det in detectors:
        for n in threads:
            sim = DartSimulator(DartConfig(collision_detector=det), ep)
            seconds, episodes, fitness = 0.0, 0, []
            for stage in (0.0, 1.0):
                body = morph.body(stage)
                targets = controller_mix(body, ep.control_steps, random)
                sim.simulate_batch(body, targets[:n], threads=n)  # build the worlds first
                t0 = time.perf_counter()
                raw = sim.simulate_batch(body, targets, threads=n)
                seconds += time.perf_counter() - t0
                episodes += len(targets)
                fitness += list(np.round(raw.front_end[:, 0] - raw.front_start[:, 0], 4))
            sim.close()
            rows.append({"legs": legs, "detector": det, "threads": n,
                         "episodes_per_s": round(episodes / seconds, 2), "fitness": fitness})
            print(json.dumps(rows[-1]), flush=True)
    return rows


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--legs", default="4,8", help="comma-separated leg counts")
    p.add_argument("--detectors", default="ode,fcl,bullet,dart")
    p.add_argument("--threads", default="1", help="comma-separated thread counts")
    p.add_argument("--random", type=int, default=4, help="random-control episodes per stage")
    a = p.parse_args(argv)
    for legs in map(int, a.legs.split(",")):
        measure(legs, a.detectors.split(","), [int(t) for t in a.threads.split(",")], a.random)


if __name__ == "__main__":
    main()
