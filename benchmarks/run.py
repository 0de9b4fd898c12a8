"""The evaluation benchmark: raw engines vs the framework's evaluators, and a generation's cost.

    python -m benchmarks            # full: every importable engine x quadruped, octopod
    python -m benchmarks --smoke    # ~30 s: MuJoCo (and pybullet) quadruped, few episodes
    python -m benchmarks --engines mujoco --morphs octopod --repeats 5
    python -m benchmarks --default-run   # also whole runs beside the raw engine (long; whole_run.py)

Prints one line per engine x morphology and writes ``benchmarks/results.md`` (``--out``).
``--default-run`` adds the whole-run benchmark (:mod:`benchmarks.whole_run`: the default run,
``+experiment=paper`` for each robot and ``morph=octopod``, each with the raw engine's time
for the same episodes, and the paper study's projected wall time) in a section of its own,
and times the real ``python -m morphdev`` into ``benchmarks/default_run.txt``; with
``--smoke``, the whole runs are tiny and the real run is left out.
Timings are a benchmark, never a test: the smoke test only checks that this runs.
"""
from __future__ import annotations

import argparse
import os
import platform
import resource
import shlex
import sys
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np

from morphdev.episode import EpisodeConfig
from morphdev.plugins import get_registry

from . import raw as rawmod
from . import whole_run
from .framework import RandomControllers, build, evaluators, label, rss_mb, targets_of, time_evaluate
from .generation import breakdown
from .report import render, summary_line, write_section

# The part of results.md this benchmark writes (the other benchmarks write theirs).
BEGIN, END = "<!-- evaluation-benchmark -->", "<!-- /evaluation-benchmark -->"

ENGINES = ("mujoco", "pybullet", "dart", "ode")
MORPHS = {"quadruped": 4, "octopod": 8}
# Episodes per measurement: about a second of the engine's time at full growth.
EPISODES = {"mujoco": 50, "pybullet": 16, "dart": 16, "ode": 8}
ENGINE_MODULES = {"mujoco": "mujoco", "pybullet": "pybullet", "dart": "dartpy", "ode": "libode (system library)"}


def load() -> str:
    """The load average (1, 5, 15 min) as text."""
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def importable(engine: str) -> bool:
    """Whether ``engine``'s Python module imports here."""
    try:
        if engine == "ode":  # a system library, loaded through the backend's ctypes binding
            from morphdev_plugins.ode import binding

            binding.load()
        else:
            __import__(ENGINE_MODULES[engine])
        return True
    except ImportError:
        return False


def same(fitness: np.ndarray, ref: np.ndarray) -> str:
    """How ``fitness`` compares with ``ref``: bitwise, or the largest difference."""
    if np.array_equal(fitness, ref):
        return "bitwise"
    return f"max diff {np.max(np.abs(fitness - ref)):.1e}"


def bench_engine(engine: str, morphs: list[str], args, episode: EpisodeConfig) -> list[dict]:
    """Raw and framework measurements of ``engine`` on each morphology, repeats interleaved."""
    from morphdev_plugins.evaluators.auto import choose
    from morphdev_plugins.evaluators.config import AutoConfig

    default_name, default_cfg = choose(AutoConfig(), engine)
    default = "serial" if default_name == "serial" else label(default_name, {"workers": default_cfg.workers})
    evs = {label(n, c): (build(n, c, engine, episode), cores) for n, c, cores in evaluators(engine, args.ray)}
    local = build("serial", {}, engine, episode).local_simulator()  # the raw loops' compiled models
    combos = []
    try:
        for morph in morphs:
            body = get_registry().build("morphology", "legged", {"legs": MORPHS[morph]}).body(args.stage)
            n = args.episodes or EPISODES[engine]
            cands = RandomControllers(n, body.n_controls, seed=args.seed)
            targets = targets_of(body, cands, episode)
            loops = rawmod.loops(engine)
            raw = {name: {"cores": cores, "times": []} for name, (fn, cores) in loops.items()}
            raw["2 processes"] = {"cores": 2, "times": []}
            fw = {name: {"cores": cores, "times": []} for name, (ev, cores) in evs.items()}
            fitness = {name: time_evaluate(ev, body, cands)[1] for name, (ev, _) in evs.items()}  # warm-up
            for _ in range(args.repeats):
                for name, (fn, _) in loops.items():
                    raw[name]["times"].append(rawmod.time_loop(fn, local, body, targets) / n)
                raw["2 processes"]["times"].append(1.0 / rawmod.parallel(engine, episode, body, targets))
                for name, (ev, _) in evs.items():
                    raw_t, fitness[name] = time_evaluate(ev, body, cands)
                    fw[name]["times"].append(raw_t / n)
            for rows in (raw, fw):
                for r in rows.values():
                    r["eps"] = 1.0 / min(r["times"])  # seconds per episode -> best episodes/s
            for name, (ev, _) in evs.items():
                fw[name]["rss_main"], fw[name]["rss_workers"] = rss_mb(ev)
                fw[name]["same"] = same(fitness[name], fitness["serial"])
            combo = {"engine": engine, "morph": morph, "episodes": n, "stage": args.stage, "repeats": args.repeats,
                     "raw": raw, "framework": fw, "default": default,
                     "single": "python mj_step" if engine == "mujoco" else "step loop"}
            print(summary_line(combo), flush=True)
            combos.append(combo)
    finally:
        for ev, _ in evs.values():
            ev.close()
        local.close()
    return combos


def projection(results: dict, g: dict) -> dict:
    """The default run's wall time (300 generations, growth until 60) from the measurements."""
    out = {"eps": float("nan"), "projected_s": float("nan")}
    full = g["sim_per_generation_s"]  # if MuJoCo x quadruped was not measured
    for combo in results["combos"]:
        if combo["engine"] == "mujoco" and combo["morph"] == "quadruped" and combo["default"] in combo["framework"]:
            out["eps"] = combo["framework"][combo["default"]]["eps"]
            full = g["population"] / out["eps"]
    out["projected_s"] = (g["setup_s"] + g["first_extra_s"] + 300 * g["outside_per_generation_s"]
                          + 60 * g["sim_per_generation_s"] + 240 * full)
    return out


def main(argv: list[str] | None = None) -> None:
    """``python -m benchmarks``: measure, print a line each, write its sections of results.md."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a ~30 s run that exercises every part")
    parser.add_argument("--engines", nargs="+", default=None, choices=ENGINES)
    parser.add_argument("--morphs", nargs="+", default=None, choices=list(MORPHS))
    parser.add_argument("--episodes", type=int, default=0, help="episodes per measurement (0: per engine)")
    parser.add_argument("--repeats", type=int, default=None)
    parser.add_argument("--stage", type=float, default=1.0, help="growth stage of the measured bodies")
    parser.add_argument("--generations", type=int, default=None, help="generations of the loop breakdown (f)")
    parser.add_argument("--ray", action=argparse.BooleanOptionalAction, default=None, help="measure evaluator=ray")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--default-run", action="store_true",
                        help="also run the whole-run benchmark (benchmarks/whole_run.py: whole runs of the default "
                             "and paper configs beside the raw engine; long) and time the real `python -m morphdev` "
                             "into benchmarks/default_run.txt")
    parser.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    args = parser.parse_args(argv)
    smoke = args.smoke
    args.engines = args.engines or (["mujoco", "pybullet"] if smoke else list(ENGINES))
    args.morphs = args.morphs or (["quadruped"] if smoke else list(MORPHS))
    args.repeats = args.repeats or (1 if smoke else 3)
    args.episodes = args.episodes or (6 if smoke else 0)
    args.generations = args.generations or (2 if smoke else 10)
    if args.ray is None:
        args.ray = not smoke
    if args.ray and not importable_ray():
        args.ray = False

    episode = EpisodeConfig()
    results: dict = {"combos": [], "skipped": [], "notes": []}
    before = load()
    for engine in args.engines:
        if not importable(engine):
            results["skipped"].append(f"{engine}: {ENGINE_MODULES[engine]} is not installed")
            continue
        results["combos"] += bench_engine(engine, args.morphs, args, episode)
    gen_overrides = ["learner.population=20"] if smoke else []
    g = breakdown(args.generations, gen_overrides)
    g["first_stages"] = f"0 .. {(args.generations - 1) / 60:.2f} of the linear schedule"
    results["generation"] = g
    results["projection"] = projection(results, g)
    print(f"generation loop: {g['per_generation_s']:.3f} s/generation, outside simulation {g['outside_share']:.1%}",
          flush=True)
    ru_self = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    ru_kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    results["peak"] = {"self_mb": ru_self, "children_mb": ru_kids}
    results["meta"] = {
        "command": " ".join(["python -m benchmarks", *map(shlex.quote, sys.argv[1:] if argv is None else argv)]),
        "mode": "smoke" if smoke else "full", "cores": len(os.sched_getaffinity(0)),
        "python": platform.python_version(), "versions": versions(args.engines),
        "load_before": before, "load_after": load(),
    }
    results["notes"].append("What the misses come from and what stands in the way: docs/evaluators.md, "
                            "'Measured here'.")
    if smoke:
        results["notes"].append("smoke mode: few episodes, one repeat, NEAT population 20; numbers are not meaningful")
    whole = None
    if args.default_run:
        # The same episodes on the raw engine, in this invocation: the whole-run ratio.
        configs = {n: whole_run.CONFIGS[n] for n in (whole_run.SMOKE_CONFIGS if smoke else whole_run.CONFIGS)}
        extra = whole_run.SMOKE if smoke else []
        whole = whole_run.render(whole_run.run_all(configs, extra), results["meta"]["command"], smoke, extra)
        if not smoke:  # the CLI's own wall, interpreter start and Hydra included
            time_default_run(Path(__file__).with_name("default_run.txt"))
    for line in default_run_notes():
        results.setdefault("default_run", []).append(line)
    results["default_run"].append("beside the raw engine on the same episodes: the 'Whole run' section "
                                  "(`python -m benchmarks --default-run` or `python -m benchmarks.whole_run`)")
    text = render(results)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    # Its own part of the file: the other benchmarks' sections (servo, closed loop, soak ...) stay.
    write_section(args.out, BEGIN, END, f"{BEGIN}\n{text.rstrip()}\n{END}")
    if whole is not None:
        whole_run.write(args.out, whole)
    print(f"wrote {args.out}", flush=True)


def importable_ray() -> bool:
    """Whether Ray (an optional extra) imports here."""
    try:
        import ray  # noqa: F401

        return True
    except ImportError:
        return False


def versions(engines: list[str]) -> str:
    """The installed versions of ``engines``' packages, as text."""
    names = {"mujoco": "mujoco-core", "pybullet": "pybullet", "dart": "dartpy"}
    out = []
    for e in engines:
        try:
            if e == "ode":
                from morphdev_plugins.ode import binding

                binding.load()
                out.append(f"ODE {binding.version()}")
                continue
            out.append(f"{names[e]} {version(names[e])}")
        except Exception:
            pass
    return ", ".join(out)


def time_default_run(path: Path) -> None:
    """Run ``python -m morphdev`` (the default run) in a temporary directory; note its times."""
    import json
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory(prefix="morphdev-default-") as tmp:
        before = load()
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "morphdev", f"hydra.run.dir={tmp}/run"],
                              capture_output=True, text=True, timeout=3600)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            raise RuntimeError(f"python -m morphdev failed:\n{proc.stderr[-2000:]}")
        summary = json.loads((Path(tmp) / "run" / "summary.json").read_text())
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    path.write_text(
        f"`python -m morphdev` took {wall:.1f} s wall ({summary['wall_s']:.1f} s in the generation loop, "
        f"{summary['evaluations']} episodes, final best {summary['final_best']:+.4f}); load average before "
        f"{before}, after {load()}; peak RSS of a child so far {peak:.0f} MB "
        f"(measured {time.strftime('%Y-%m-%d %H:%M')})\n")
    print(path.read_text().strip(), flush=True)


def default_run_notes() -> list[str]:
    """A measured real default run, if ``benchmarks/default_run.txt`` holds one (see docs)."""
    path = Path(__file__).with_name("default_run.txt")
    if not path.exists():
        return ["real default run: not measured yet (`python -m benchmarks --default-run`)"]
    return [f"real default run: {line.strip()}" for line in path.read_text().splitlines() if line.strip()]


if __name__ == "__main__":
    sys.exit(main())
