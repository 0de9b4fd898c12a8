"""Cost of a generation's controller outputs: numpy arrays vs neat-python's RecurrentNetwork.

    python -m morphdev_plugins.neat.bench [--population 50] [--outputs 16] [--generations 0 30 100]

Evolves a population with a cheap output-only fitness (no physics) and, at the given
generations, times (min over repeats) the learner's ``ask`` (compiling every genome) plus
``outputs`` for the episode's 30 control steps, against building neat-python's
``RecurrentNetwork`` for every genome and running flush + 2 activations per step.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from morphdev.episode import EpisodeConfig, open_loop_inputs


def _min_time(fn, repeats: int) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(repeats):
        t = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t)
    return best, result


def _neat_outputs(learner, inputs: np.ndarray) -> np.ndarray:
    import neat

    out = []
    for genome in learner.population.values():
        net = neat.nn.RecurrentNetwork.create(genome, learner.neat_config)
        rows = []
        for u in inputs:
            net.reset()
            for _ in range(learner.config.activations):
                o = net.activate(list(u))
            rows.append(o)
        out.append(rows)
    return np.array(out)


def _toy_fitness(out: np.ndarray) -> np.ndarray:
    k = np.arange(out.shape[1])
    target = 0.5 + 0.4 * np.sin(k[:, None] + np.linspace(0, np.pi, out.shape[2])[None, :])
    return -np.mean((out - target) ** 2, axis=(1, 2))


def main(argv: list[str] | None = None) -> None:
    from morphdev.plugins import get_registry

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--population", type=int, default=50)
    ap.add_argument("--outputs", type=int, default=16, help="16: the octopod")
    ap.add_argument("--generations", type=int, nargs="+", default=[0, 30, 100])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    inputs = open_loop_inputs(EpisodeConfig())
    learner = get_registry().build("learner", "neat", {"population": args.population},
                                   n_inputs=2, n_outputs=args.outputs, seed=args.seed)
    tell_times = []
    for g in range(max(args.generations) + 1):
        if g in args.generations:
            # every genome compiled (the learner reuses the nets of genomes it has compiled)
            t_ask, cands = _min_time(lambda: (learner._nets.clear(), learner.ask())[1], args.repeats)
            t_out, out = _min_time(lambda: cands.outputs(inputs), args.repeats)
            t_neat, ref = _min_time(lambda: _neat_outputs(learner, inputs), max(1, args.repeats // 2))
            sizes = [genome.size() for genome in learner.population.values()]
            print(f"generation {g:4d}: {np.mean([s[0] for s in sizes]):5.1f} nodes, "
                  f"{np.mean([s[1] for s in sizes]):5.1f} enabled links per genome | numpy: compile "
                  f"{t_ask * 1e3:6.2f} ms + outputs {t_out * 1e3:5.2f} ms | neat RecurrentNetwork "
                  f"{t_neat * 1e3:7.1f} ms | max |diff| {np.abs(out - ref).max():.1e}")
        out = learner.ask().outputs(inputs)
        t = time.perf_counter()
        learner.tell(_toy_fitness(out))
        tell_times.append(time.perf_counter() - t)
    print(f"tell (stagnation, reproduction, speciation): median {np.median(tell_times) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
