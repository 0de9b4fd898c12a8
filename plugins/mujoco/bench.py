"""A short speed measurement of the MuJoCo backend's batch paths (not a test).

    python -m morphdev_plugins.mujoco.bench [--episodes 40] [--legs 4 8] [--repeats 2]
    python -m morphdev_plugins.mujoco.bench --growth [--engine pybullet] [--threads 1]

Prints episodes per wall second (and per CPU second of this process, which contention by
other processes does not change) for the Python ``mj_step`` loop (1 thread), ``mujoco.rollout`` and
``mujoco.batch`` (1 and 2 threads), on random controls of the fully grown robots, taking
the best of ``--repeats`` interleaved runs (the machine is shared). The full framework
benchmark is ``benchmarks/``.

``--growth`` (any backend, ``--engine``) times a growing robot against a fixed one: each
round runs the same controls on the fixed body again, on a new growth stage with the
compiled model dropped first (what every growth stage cost when models were keyed by the
whole body), and on a new stage with the model kept (posed in place), interleaved.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from morphdev.episode import EpisodeConfig
from morphdev.plugins import get_registry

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


def _forget(sim) -> None:
    """Drop every compiled model of ``sim`` (a benchmark may reach into a backend)."""
    if hasattr(sim, "_drop"):
        sim._drop()
    else:
        sim._cache.clear()


def _model(sim, body, threads: int) -> None:
    """Look up (compile or pose) ``body``'s model as ``simulate_batch`` would."""
    if hasattr(sim, "_datas"):
        sim._datas(body, threads)
    elif hasattr(sim, "_load"):
        sim._load(body)
    else:
        sim.compiled(body)


def growth(engine: str, legs: int, episodes: int, rounds: int, threads: int) -> dict:
    """Seconds per batch, summed over rounds: a new stage recompiled, a new stage reused
    (posed in place), and that body again (fixed). The three bodies of a round are 1e-4 of
    the growth apart, so their episodes cost the same; the recompiled one goes first in
    every other round."""
    reg = get_registry()
    morph = reg.build("morphology", "legged", {"legs": legs})
    sim = reg.build("simulator", engine, {}, prefix="sim", episode=EpisodeConfig())
    rng = np.random.default_rng(0)
    unit = rng.uniform(0.0, 1.0, (episodes, sim.episode.control_steps, morph.body(0.0).n_controls))
    sim.simulate_batch(morph.body(0.1), morph.body(0.1).targets_from_unit(unit), threads)  # warm-up
    times = {"fixed": 0.0, "recompiled": 0.0, "reused": 0.0}
    cpu, model = dict(times), dict(times)
    for i in range(rounds):
        stage = 0.2 + 0.6 * i / max(1, rounds - 1)
        order = ["recompiled", "reused", "fixed"] if i % 2 == 0 else ["reused", "fixed", "recompiled"]
        for name in order:
            body = morph.body(stage + (1e-4 if name == "recompiled" else 0.0))
            targets = body.targets_from_unit(unit)
            if name == "recompiled":
                _forget(sim)
            t0, c0 = time.perf_counter(), time.process_time()
            _model(sim, body, threads)  # what simulate_batch does first, timed on its own
            model[name] += time.process_time() - c0
            sim.simulate_batch(body, targets, threads)
            times[name] += time.perf_counter() - t0
            cpu[name] += time.process_time() - c0
    sim.close()
    return {"wall": times, "cpu": cpu, "model": model}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--legs", type=int, nargs="+", default=[4, 8])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--integrator", default=None)
    parser.add_argument("--growth", action="store_true", help="growing vs fixed body instead of the paths")
    parser.add_argument("--engine", default="mujoco", help="--growth: the backend")
    parser.add_argument("--threads", type=int, default=2, help="--growth: simulate_batch threads")
    parser.add_argument("--rounds", type=int, default=10, help="--growth: interleaved rounds")
    args = parser.parse_args()
    if args.growth:
        for legs in args.legs:
            out = growth(args.engine, legs, args.episodes, args.rounds, args.threads)
            m = {k: 1e3 * v / args.rounds for k, v in out.pop("model").items()}
            print(f"{args.engine} legs={legs}: the model of a new stage, compiled {m['recompiled']:.2f} ms, "
                  f"reused {m['reused']:.2f} ms CPU (a known body {m['fixed']:.3f} ms)", flush=True)
            for clock, t in out.items():
                print(f"{args.engine} legs={legs} {args.episodes} episodes x{args.threads} threads, "
                      f"{args.rounds} rounds, {clock}: batch {1e3 * t['fixed'] / args.rounds:.1f} ms; "
                      f"fixed/growing recompiled {t['fixed'] / t['recompiled']:.3f}, "
                      f"fixed/growing reused {t['fixed'] / t['reused']:.3f} "
                      f"(a stage recompiled {1e3 * (t['recompiled'] - t['fixed']) / args.rounds:+.1f} ms, "
                      f"reused {1e3 * (t['reused'] - t['fixed']) / args.rounds:+.1f} ms)", flush=True)
        return
    overrides = {"integrator": args.integrator} if args.integrator else {}
    for legs in args.legs:
        out = measure(legs, args.episodes, args.repeats, overrides)
        cells = "  ".join(f"{p}x{t}: {v:6.1f}" for (p, t), v in out["eps"].items())
        print(f"legs={legs} episodes/s        {cells}  bitwise_equal={out['bitwise_equal']}", flush=True)
        cells = "  ".join(f"{p}x{t}: {v:6.1f}" for (p, t), v in out["eps_per_cpu_s"].items())
        print(f"legs={legs} episodes/CPU-s    {cells}", flush=True)


if __name__ == "__main__":
    main()
