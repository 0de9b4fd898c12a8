"""A short speed measurement of the MuJoCo backend's batch paths (not a test).

    python -m morphdev_plugins.mujoco.bench [--episodes 40] [--legs 4 8] [--repeats 2]

Prints episodes per wall second (and per CPU second of this process, which contention by
other processes does not change) for the Python ``mj_step`` loop (1 thread), ``mujoco.rollout`` and
``mujoco.batch`` (1 and 2 threads), on random controls of the fully grown robots, taking
the best of ``--repeats`` interleaved runs (the machine is shared). The full framework
benchmark is ``benchmarks/`` (issue 5).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from morphdev.episode import EpisodeConfig
from morphdev.registry import get_registry

PATHS = (("python", 1), ("rollout", 1), ("rollout", 2), ("batch", 1), ("batch", 2))


def measure(legs: int, episodes: int, repeats: int, overrides: dict | None = None) -> dict:
    """Best episodes/s of each (path, threads) for the ``legs``-legged robot at stage 1."""
    reg = get_registry()
    body = reg.build("morphology", "legged", {"legs": legs}).body(1.0)
    sim = reg.build("simulator", "mujoco", overrides or {}, prefix="sim", episode=EpisodeConfig())
    rng = np.random.default_rng(0)
    targets = body.targets_from_unit(rng.uniform(0.0, 1.0, (episodes, sim.episode.control_steps, body.n_controls)))
    best = {key: 0.0 for key in PATHS}
    cpu = {key: 0.0 for key in PATHS}
    results = {}
    for _ in range(repeats):
        for path, threads in PATHS:
            sim.config.batch_path = path
            t0, c0 = time.perf_counter(), time.process_time()
            results[path, threads] = sim.simulate_batch(body, targets, threads)
            best[path, threads] = max(best[path, threads], episodes / (time.perf_counter() - t0))
            cpu[path, threads] = max(cpu[path, threads], episodes / (time.process_time() - c0))
    ref = results["python", 1]
    same = all(np.array_equal(r.front_end, ref.front_end, equal_nan=True) for r in results.values())
    sim.close()
    return {"eps": best, "eps_per_cpu_s": cpu, "bitwise_equal": same}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--legs", type=int, nargs="+", default=[4, 8])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--integrator", default=None)
    args = parser.parse_args()
    overrides = {"integrator": args.integrator} if args.integrator else {}
    for legs in args.legs:
        out = measure(legs, args.episodes, args.repeats, overrides)
        cells = "  ".join(f"{p}x{t}: {v:6.1f}" for (p, t), v in out["eps"].items())
        print(f"legs={legs} episodes/s        {cells}  bitwise_equal={out['bitwise_equal']}", flush=True)
        cells = "  ".join(f"{p}x{t}: {v:6.1f}" for (p, t), v in out["eps_per_cpu_s"].items())
        print(f"legs={legs} episodes/CPU-s    {cells}", flush=True)


if __name__ == "__main__":
    main()
