"""Where ``evaluator=pool``'s time goes, in CPU time (which a loaded machine distorts least).

    python -m benchmarks.pool_parts                                  # pybullet, dart x quadruped, octopod
    python -m benchmarks.pool_parts --engines dart --morphs quadruped --episodes 16 50

For each engine x morphology x population size, with the benchmark's controllers
(:class:`~benchmarks.framework.RandomControllers`, the same bodies as ``python -m benchmarks``):

- **per episode**: each episode's CPU time, run alone in this process (best of
  ``--passes``), and the cost of one worker call besides its episodes (the body it is
  sent, the call itself);
- **imbalance** of a split over 2 workers, max(worker sums) / mean(worker sums): the
  old contiguous halves, and the pool's dispatch (:func:`~morphdev_plugins.evaluators.slices.dispatch_chunks`,
  replayed on the measured costs: each chunk goes to the worker that frees up first);
- **main process's parts**: control generation and fitness (before the first send and after
  the last reply), pickling, and its CPU per round trip (from the real pool below: the
  extra main CPU of the chunks over the halves per extra call), during which that worker waits;
- **expected 2-worker ratio** against the engine's own 2-process scaling (2.0 in CPU
  time: each of its processes runs all the episodes, so it is perfectly balanced):
  ``(main + sum) / (main + slowest worker) / 2``, for both splits;
- **a real pool x2**, halves and chunks alternating generation by generation: per
  generation, the main process's and each worker's CPU time, and the workers' idle share
  of the wall time (wall time is distorted by other load: read it next to the CPU times).
"""
from __future__ import annotations

import argparse
import heapq
import pickle
import time

import numpy as np
import psutil

from morphdev.episode import EpisodeConfig, fitness_from, open_loop_inputs
from morphdev.plugins import get_registry

from .framework import RandomControllers, build, targets_of

MORPHS = {"quadruped": 4, "octopod": 8}


def episode_costs(sim, body, targets: np.ndarray, passes: int) -> np.ndarray:
    """CPU seconds of each episode run alone (one simulate_batch call each), best of ``passes``."""
    sim.simulate_batch(body, targets[:1], threads=1)  # compile and warm outside the timing
    costs = np.full(len(targets), np.inf)
    for _ in range(passes):
        for i in range(len(targets)):
            t0 = time.thread_time()
            sim.simulate_batch(body, targets[i:i + 1], threads=1)
            costs[i] = min(costs[i], time.thread_time() - t0)
    return costs


def call_overhead(sim, body, targets: np.ndarray, reps: int = 20) -> float:
    """CPU seconds of a worker call besides its episodes: unpickling the body it is sent (a new
    object each call, as in a worker) and a simulate_batch call with no episode (best of ``reps``)."""
    blob = pickle.dumps(body, protocol=5)
    best = np.inf
    for _ in range(reps):
        t0 = time.thread_time()
        sim.simulate_batch(pickle.loads(blob), targets[:0], threads=1)
        best = min(best, time.thread_time() - t0)
    return best


def replay(costs: np.ndarray, chunks: list[tuple[int, int]], workers: int, per_call: float) -> np.ndarray:
    """Each worker's busy CPU time when ``chunks`` go, in order, to the worker that frees up first."""
    free = [(0.0, w) for w in range(workers)]
    busy = np.zeros(workers)
    for a, b in chunks:
        t, w = heapq.heappop(free)
        cost = per_call + costs[a:b].sum()
        busy[w] += cost
        heapq.heappush(free, (t + cost, w))
    return busy


def cpu_of(fn, reps: int = 20) -> float:
    """Mean CPU seconds of ``fn()``."""
    t0 = time.process_time()
    for _ in range(reps):
        fn()
    return (time.process_time() - t0) / reps


def serial_parts(body, cands, episode: EpisodeConfig, targets: np.ndarray, chunks) -> dict:
    """CPU seconds of the main process's own parts of one generation."""
    from morphdev_plugins.evaluators.slices import result_to_arrays

    inputs = open_loop_inputs(episode)
    p = len(targets)
    start, end = np.random.default_rng(0).normal(size=(p, 3)), np.random.default_rng(1).normal(size=(p, 3))
    unstable = np.zeros(p, dtype=bool)
    from morphdev.simulator import BatchResult

    reply = [pickle.dumps(("ok", result_to_arrays(BatchResult(start[a:b], end[a:b], unstable[a:b]))), protocol=5)
             for a, b in chunks]
    return {
        "targets": cpu_of(lambda: body.targets_from_unit(cands.outputs(inputs))),
        "send": cpu_of(lambda: [pickle.dumps(("run", body, targets[a:b]), protocol=5) for a, b in chunks]),
        "receive": cpu_of(lambda: [pickle.loads(r) for r in reply]),
        "fitness": cpu_of(lambda: fitness_from(start, end, unstable, episode, body.front_x0)),
    }


def real_pool(engine: str, episode: EpisodeConfig, body, cands, generations: int) -> dict:
    """Per split, CPU and wall seconds per generation on one 2-worker pool (after a warm-up).

    The splits alternate generation by generation on the same workers, so that a change in
    the machine's load reaches both alike: "halves" hands each worker one contiguous half
    (the pool's earlier split), "chunks" is the pool's own dispatch.
    """
    from morphdev_plugins.evaluators import pool as poolmod
    from morphdev_plugins.evaluators.slices import contiguous_slices, dispatch_chunks

    splits = {"halves": contiguous_slices, "chunks": dispatch_chunks}
    ev = build("pool", {"workers": 2}, engine, episode)
    out = {name: {"wall": 0.0, "main": 0.0, "workers": np.zeros(2)} for name in splits}
    try:
        ev.evaluate(body, cands)  # start the workers, compile the model
        procs = [psutil.Process(pid) for pid in ev.worker_pids() if pid is not None]
        for _ in range(generations):
            for name, split in splits.items():
                poolmod.dispatch_chunks = split
                cpu0 = np.array([sum(p.cpu_times()[:2]) for p in procs])
                m0, t0 = time.process_time(), time.perf_counter()
                ev.evaluate(body, cands)
                out[name]["wall"] += (time.perf_counter() - t0) / generations
                out[name]["main"] += (time.process_time() - m0) / generations
                out[name]["workers"] += (np.array([sum(p.cpu_times()[:2]) for p in procs]) - cpu0) / generations
    finally:
        poolmod.dispatch_chunks = dispatch_chunks
        ev.close()
    return out


def measure(engine: str, morph: str, n: int, args, episode: EpisodeConfig) -> None:
    from morphdev_plugins.evaluators.slices import contiguous_slices, dispatch_chunks

    body = get_registry().build("morphology", "legged", {"legs": MORPHS[morph]}).body(args.stage)
    cands = RandomControllers(n, body.n_controls, seed=args.seed)
    targets = targets_of(body, cands, episode)
    sim = build("serial", {}, engine, episode).local_simulator()
    try:
        costs = episode_costs(sim, body, targets, args.passes)
        per_call = call_overhead(sim, body, targets)
    finally:
        sim.close()
    total = costs.sum()
    print(f"\n== {engine} / {morph}, {n} episodes: episode CPU mean {costs.mean() * 1e3:.1f} ms, "
          f"min {costs.min() * 1e3:.1f}, max {costs.max() * 1e3:.1f} (cv {costs.std() / costs.mean():.0%}); "
          f"a worker call besides its episodes {per_call * 1e3:.2f} ms")
    splits = {"halves": contiguous_slices(n, 2), "chunks": dispatch_chunks(n, 2)}
    real = real_pool(engine, episode, body, cands, args.generations) if args.generations else {}
    # The main process's CPU per round trip (wait, receive, send), from the real pool: what the
    # chunks' extra round trips cost it. Each one keeps its worker waiting that long.
    trip = None
    if real and len(splits["chunks"]) > len(splits["halves"]):
        trip = max(0.0, (real["chunks"]["main"] - real["halves"]["main"])
                   / (len(splits["chunks"]) - len(splits["halves"])))
    for name, chunks in splits.items():
        busy = replay(costs, chunks, 2, per_call)
        parts = serial_parts(body, cands, episode, targets, chunks)
        ends = parts["targets"] + parts["fitness"]  # before the first send, after the last reply
        rt = trip if trip is not None else (parts["send"] + parts["receive"]) / len(chunks)
        one = ends + total + per_call + rt  # pool x1: one call with every episode
        two = ends + busy.max() + rt * len(chunks) / 2
        serial = ends + rt * len(chunks) / 2
        print(f"  {name:6s} {len(chunks):2d} calls: imbalance {busy.max() / busy.mean():.3f}; main process "
              f"{serial / two:.1%} of a 2-worker generation (control generation {parts['targets'] * 1e3:.2f} ms, "
              f"fitness {parts['fitness'] * 1e3:.2f} ms, pickling {parts['send'] * 1e3:.2f} + "
              f"{parts['receive'] * 1e3:.2f} ms, per round trip {rt * 1e3:.2f} ms); "
              f"expected scaling {one / two:.3f} -> ratio {one / two / 2:.3f}")
    for name, r in real.items():
        idle = [1.0 - w / r["wall"] for w in r["workers"]]
        print(f"  real pool x2, {name:6s} (wall distorted by load): {r['wall'] * 1e3:.0f} ms/generation, "
              f"main CPU {r['main'] * 1e3:.1f} ms, worker CPU " + " / ".join(f"{w * 1e3:.0f}" for w in r["workers"])
              + " ms, worker idle " + " / ".join(f"{x:.0%}" for x in idle)
              + f", worker CPU max/mean {max(r['workers']) / np.mean(r['workers']):.3f}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.pool_parts", description=__doc__.splitlines()[0])
    parser.add_argument("--engines", nargs="+", default=["pybullet", "dart"], choices=["mujoco", "pybullet", "dart"])
    parser.add_argument("--morphs", nargs="+", default=list(MORPHS), choices=list(MORPHS))
    parser.add_argument("--episodes", nargs="+", type=int, default=[16, 50])
    parser.add_argument("--passes", type=int, default=2, help="runs of each episode (best of)")
    parser.add_argument("--generations", type=int, default=3, help="generations per split on a real pool x2 (0: skip)")
    parser.add_argument("--stage", type=float, default=1.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    episode = EpisodeConfig()
    print(f"load average {' '.join(f'{x:.2f}' for x in psutil.getloadavg())}; CPU times per process")
    for engine in args.engines:
        for morph in args.morphs:
            for n in args.episodes:
                measure(engine, morph, n, args, episode)


if __name__ == "__main__":
    main()
