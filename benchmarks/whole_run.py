"""The whole run against the raw engine: the real experiment and ``mujoco.rollout`` on the same episodes.

    python -m benchmarks.whole_run                       # default; +experiment=paper; octopod; ...
    python -m benchmarks.whole_run --smoke               # tiny sizes, every part exercised
    python -m benchmarks.whole_run generations=20 growth.until=10   # overrides go to every configuration
    python -m benchmarks.whole_run --config "+experiment=paper morph=hexapod"

Each configuration runs in this process through ``plan`` / ``run_experiment``, the generation
loop, run directory, history, checkpoints and recording of ``python -m morphdev``. Its
evaluator is the configured one (``evaluator=auto``: on MuJoCo ``batched`` on ``workers``
threads), wrapped by a shim registered under its own name: after each of the framework's
``simulate(body, targets)`` calls the shim runs the raw engine (:func:`benchmarks.raw.mujoco_rollout`,
on as many threads as the evaluator) on the same compiled model and the same targets, times
that call alone, and checks that its episodes end where the framework's did (the front
point from the raw final qpos, bitwise). So:

- raw time: the sum of the raw calls, the engine alone on exactly the run's episodes;
- framework time: the run's wall minus the raw calls made inside it;
- whole-run ratio: raw time / framework time (the framework's episodes/s over the engine's).

Growing vs grown: generations with stage < 1 against those at stage 1 (generation 0 left
out of both: it carries the run's one-off costs). The engine itself is not equally fast on
both (shorter legs, other contacts), so the target is on the framework *relative to* the
engine: (framework growing eps/s / framework grown eps/s) / (the same ratio for raw), which
is the framework's share of raw speed while growing over its share when grown.

The projection of the paper study (docs/paper.md: 3 robots x 7 growth settings x 30 seeds,
300 generations of 50) uses the ``+experiment=paper`` measurements: per robot, the framework's
seconds per episode growing and grown and the rest of a run, summed over the design; per
core (the paper config runs each job on one core), and on this machine with its cores
running jobs side by side.
"""
from __future__ import annotations

import argparse
import os
import shlex
import time
from pathlib import Path

import numpy as np

from morphdev import hookimpl
from morphdev.cores import available_cores
from morphdev.experiment import plan
from morphdev.plugins import get_registry

from . import raw as rawmod
from .generation import compose, run_with
from .report import TARGET_RATIO, mark, write_section

BEGIN, END = "<!-- whole-run-benchmark -->", "<!-- /whole-run-benchmark -->"
STORE = "whole_run.json"  # beside results.md: the measurements its table is rendered from
TARGET_GROWTH = 0.95  # framework's growing/grown >= 0.95 x the engine's own

# Name -> overrides. The paper's three robots are all measured so that the study's
# projection stands on measured rates for each.
CONFIGS = {
    "default": [],
    "+experiment=paper": ["+experiment=paper"],
    "morph=octopod": ["morph=octopod"],
    "+experiment=paper morph=hexapod": ["+experiment=paper", "morph=hexapod"],
    "+experiment=paper morph=octopod": ["+experiment=paper", "morph=octopod"],
}
# Small enough for a test; growth.until=2 gives growing and grown generations after generation 0.
SMOKE = ["generations=5", "learner.population=8", "growth.until=2"]
SMOKE_CONFIGS = ("default", "+experiment=paper", "morph=octopod")

# The paper's design (docs/paper.md, "The design").
ROBOTS = {"quadruped": 4, "hexapod": 6, "octopod": 8}
CONDITIONS = (0, 20, 40, 60, 80, 100, 120)
SEEDS, GENERATIONS, POPULATION = 30, 300, 50


def load() -> str:
    """The load average (1, 5, 15 min): other work on the cores shows here."""
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


class _Generations:
    """A plugin on ``morphdev_generation_end``: each generation's stage and when it ended."""

    def __init__(self):
        self.start = None
        self.ends: list[float] = []
        self.stages: list[float] = []

    @hookimpl
    def morphdev_generation_end(self, generation, record, run_dir, run):
        """Note the generation's end time and stage (the loop's start, at the first)."""
        if self.start is None:
            self.start = run.started  # set just before the loop's first generation
        self.ends.append(time.perf_counter())
        self.stages.append(float(record["stage"]))


def _same_episodes(sim, body, qpos: np.ndarray, result) -> tuple[int, int]:
    """(episodes compared, episodes that differ): raw final qpos -> front point vs the framework's.

    Episodes the framework marked unstable have no front point (NaN) and are not compared.
    """
    import mujoco

    c = sim.compiled(body)
    d = mujoco.MjData(c.model)
    compared = differ = 0
    for i in np.flatnonzero(~np.asarray(result.unstable)):
        d.qpos[:] = qpos[i]
        mujoco.mj_kinematics(c.model, d)
        compared += 1
        differ += not np.array_equal(d.site_xpos[c.front_site], result.front_end[i])
    return compared, differ


def _register_shim(evaluator: str, clock: dict) -> str:
    """Register the configured evaluator wrapped by the raw-beside-it shim; return its name."""
    reg = get_registry()
    entry = reg.entry("evaluator", evaluator)

    def shim_evaluator(config, spec):
        if spec.name != "mujoco":
            raise SystemExit(f"whole_run: the raw side is mujoco.rollout; sim={spec.name} has none here")
        import mujoco.rollout

        ev = entry.factory(config, spec=spec)
        threads = int(getattr(ev, "threads", 1))
        clock.update(chosen=getattr(ev, "chosen", evaluator), threads=threads, raw=[], episodes=[],
                     sim=[], checks=[], compared=0, differ=0)
        # Kept for the run, as the backend keeps its own: the raw side pays no pool start per call.
        pool = mujoco.rollout.Rollout(nthread=0 if threads == 1 else threads)
        clock["pool"] = pool
        inner = ev.simulate

        def simulate(body, targets):
            t0 = time.perf_counter()
            result = inner(body, targets)
            after = time.perf_counter()
            clock["sim"].append(after - t0)
            sim = ev.local_simulator()
            sim.compiled(body)  # the framework's model, posed for this body: no compile in the raw time
            t0 = time.perf_counter()
            qpos = rawmod.mujoco_rollout(sim, body, targets, threads, pool)
            t1 = time.perf_counter()
            clock["raw"].append(t1 - t0)
            clock["episodes"].append(len(targets))
            compared, differ = _same_episodes(sim, body, qpos, result)
            clock["compared"] += compared
            clock["differ"] += differ
            # The benchmark's own work around the raw call (posing its model, the check): not the run's.
            clock["checks"].append(time.perf_counter() - after - (t1 - t0))
            return result

        ev.simulate = simulate  # an instance attribute: evaluate() finds it
        return ev

    reg.add("evaluator", "bench-whole-run", shim_evaluator, config=entry.config)
    return "bench-whole-run"


def _robot(overrides: list[str]) -> str:
    morph = [o.split("=", 1)[1] for o in overrides if o.startswith("morph=")]
    return morph[-1] if morph else "quadruped"


def measure(overrides: list[str], name: str = "") -> dict:
    """Run one configuration with the raw engine beside it; the times, ratios and checks.

    ``name`` labels it in the table (by default its overrides).
    """
    before = load()
    cfg = compose(["progress=false", *overrides])
    p = plan(cfg)
    clock: dict = {}
    p.names["evaluator"] = _register_shim(p.names["evaluator"], clock)
    gens = _Generations()
    try:
        summary, total = run_with(p, gens)
    finally:
        if clock.get("pool") is not None:
            clock.pop("pool").close()
    raw = np.array(clock["raw"])
    eps = np.array(clock["episodes"])
    if len(raw) != len(gens.ends):
        raise RuntimeError(f"{len(raw)} simulate calls for {len(gens.ends)} generations: not one batch each")
    wall = np.diff([gens.start, *gens.ends])
    # Each generation's framework time: its wall minus the raw call made in it and the check
    # of its episodes against the raw ones.
    fw = wall - raw - np.array(clock["checks"])
    stages = np.array(gens.stages)
    steady = np.arange(len(wall)) >= 1
    growing, grown = steady & (stages < 1.0), steady & (stages >= 1.0)

    def rate(sel, seconds):
        return float(eps[sel].sum() / seconds[sel].sum()) if sel.any() else float("nan")

    out = {
        "name": name or " ".join(overrides) or "default", "overrides": overrides, "robot": _robot(overrides), "paper": "+experiment=paper" in overrides,
        "generations": len(wall), "episodes": int(summary["evaluations"]), "population": int(eps.max()),
        "evaluator": f"{cfg.evaluator.name} -> {clock['chosen']}", "threads": clock["threads"],
        "total_s": total, "loop_s": float(summary["wall_s"]), "raw_s": float(raw.sum()),
        "sim_s": float(np.sum(clock["sim"])),
        "compared": clock["compared"], "differ": clock["differ"],
        "n_growing": int(growing.sum()), "n_grown": int(grown.sum()),
        "fw_growing_eps": rate(growing, fw), "fw_grown_eps": rate(grown, fw),
        "raw_growing_eps": rate(growing, raw), "raw_grown_eps": rate(grown, raw),
        "load_before": before, "load_after": load(),
    }
    out["checks_s"] = float(np.sum(clock["checks"]))
    out["framework_s"] = total - out["raw_s"] - out["checks_s"]
    out["ratio"] = out["raw_s"] / out["framework_s"]
    out["loop_ratio"] = out["raw_s"] / (out["loop_s"] - out["raw_s"] - out["checks_s"])
    out["fw_growth"] = out["fw_growing_eps"] / out["fw_grown_eps"]
    out["raw_growth"] = out["raw_growing_eps"] / out["raw_grown_eps"]
    out["growth_relative"] = out["fw_growth"] / out["raw_growth"]
    # The run's time outside its steady generations (setup, generation 0, the end): the
    # projection adds it once per run.
    out["overhead_s"] = out["framework_s"] - float(fw[steady].sum())
    out["raw_overhead_s"] = float(raw[~steady].sum())
    return out


def _paper_run_s(m: dict, until: int, framework: bool = True) -> float:
    """Projected seconds of one paper run (300 x 50, growth until ``until``) from a measurement."""
    growing = max(min(until, GENERATIONS) - 1, 0)  # generations 1 .. until-1 have stage < 1
    grown = GENERATIONS - 1 - growing
    side = "fw" if framework else "raw"
    per_ep = {k: 1.0 / m[f"{side}_{k}_eps"] for k in ("growing", "grown")}
    # Episodes a generation as the measured learner evaluates them: MultiNEAT with the
    # authors' parameters rounds each species' offspring up, more than the population of 50.
    per_generation = m["episodes"] / m["generations"]
    overhead = m["overhead_s"] if framework else m["raw_overhead_s"] * per_generation / m["population"]
    return overhead + per_generation * (growing * per_ep["growing"] + grown * per_ep["grown"])


def projection(measured: list[dict]) -> dict | None:
    """The paper study's wall time per core and on this machine, from the paper measurements.

    A robot not measured takes the per-run times interpolated linearly in its leg count
    between the measured robots (the nearest one outside them); it is named as estimated.
    """
    paper = {m["robot"]: m for m in measured if m["paper"] and m["robot"] in ROBOTS
             and m["n_growing"] and m["n_grown"]}
    if not paper:
        return None
    per_robot = {}
    for robot, legs in ROBOTS.items():
        runs = {}
        for side in (True, False):
            have = sorted((ROBOTS[r], [_paper_run_s(m, g, side) for g in CONDITIONS]) for r, m in paper.items())
            xs = [x for x, _ in have]
            cols = np.array([v for _, v in have])
            runs[side] = [float(np.interp(legs, xs, cols[:, j])) for j in range(len(CONDITIONS))]
        per_robot[robot] = {"framework": SEEDS * sum(runs[True]), "raw": SEEDS * sum(runs[False]),
                            "measured": robot in paper}
    cores = available_cores()
    fw = sum(r["framework"] for r in per_robot.values())
    raw = sum(r["raw"] for r in per_robot.values())
    return {"per_robot": per_robot, "per_core_s": fw, "raw_per_core_s": raw, "cores": cores,
            "machine_s": fw / cores, "raw_machine_s": raw / cores,
            "runs": len(ROBOTS) * len(CONDITIONS) * SEEDS}


def _h(seconds: float) -> str:
    return f"{seconds / 3600:.1f} h" if seconds >= 3600 else f"{seconds:.0f} s"


def render(results: list[dict], command: str, smoke: bool, extra: list[str] = ()) -> str:
    """The results.md section: one row per configuration, then the study's projection.

    ``extra``: the overrides every configuration was run with beside its own.
    """
    lines = [
        "## Whole run: the framework against the raw engine on the same episodes",
        "",
        f"Command: {command}. Each configuration runs in-process through `run_experiment` (the CLI's "
        "loop, run directory, checkpoints and recording); after every `simulate` call a shim runs "
        "`mujoco.rollout` (benchmarks/raw.py) on the same compiled model and targets on the evaluator's "
        "thread count. *Framework* = the run's wall (set-up included) minus those raw calls and the "
        "benchmark's own work beside them (posing the model, the check below); *raw* = their "
        "sum; *ratio* = raw / framework, target >= 0.9. *Same episodes*: the raw final qpos gives the "
        "framework's front point bitwise in every stable episode. *Growing/grown*: eps/s on generations "
        "with stage < 1 over stage 1 (generation 0 left out); the target is the framework's relative to "
        "the engine's own, >= 0.95."
        + (f" Every configuration also with `{' '.join(extra)}`." if extra else ""),
        "",
        "| configuration | evaluator (threads) | generations x episodes | framework | raw | ratio | >= 0.9 | "
        "loop-only ratio | same episodes | growing/grown: framework | raw | relative | >= 0.95 | load before / after |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for m in results:
        same = f"{m['compared']} of {m['compared']}" if m["differ"] == 0 else f"**{m['differ']} differ**"
        rel = m["growth_relative"]
        if m["n_growing"] and m["n_grown"]:
            growth = f"{m['fw_growth']:.2f} | {m['raw_growth']:.2f} | {rel:.2f} | {mark(rel >= TARGET_GROWTH)}"
        else:  # a run cut before the body is grown (or one with no growth) has only one side
            growth = "n/a | n/a | n/a | needs growing and grown generations after generation 0"
        lines.append(
            f"| {m['name']} | {m['evaluator']} ({m['threads']}) | {m['generations']} ({m['n_growing']} growing, "
            f"{m['n_grown']} grown) -> {m['episodes']} | {m['framework_s']:.1f} s | {m['raw_s']:.1f} s | "
            f"{m['ratio']:.2f} | {mark(m['ratio'] >= TARGET_RATIO)} | {m['loop_ratio']:.2f} | {same} | "
            f"{growth} | {m['load_before']} / {m['load_after']} |")
    proj = projection(results)
    lines.append("")
    if proj:
        lines += [
            f"**The paper study** ({proj['runs']} runs: 3 robots x growth until {{{', '.join(map(str, CONDITIONS))}}} "
            f"x {SEEDS} seeds, {GENERATIONS} generations of a population of {POPULATION}; docs/paper.md), projected "
            "from the `+experiment=paper` rows: per robot, the framework's seconds per episode growing and grown "
            "times the episodes a generation the row's learner evaluated, and the rest of a run once per run. The paper config runs each job on one core; *this machine* puts "
            f"its {proj['cores']} cores to work side by side (hydra/launcher=joblib) and assumes jobs do not "
            "slow each other (the engine's own 2-process scaling in the evaluation table says how far that holds).",
            "",
            "| robot | per core (framework) | per core (raw engine alone) |",
            "|---|---|---|",
        ]
        for robot, r in proj["per_robot"].items():
            note = "" if r["measured"] else " (estimated from the measured robots by leg count)"
            lines.append(f"| {robot}{note} | {_h(r['framework'])} | {_h(r['raw'])} |")
        lines += [
            f"| **whole study, one core** | **{_h(proj['per_core_s'])}** | {_h(proj['raw_per_core_s'])} |",
            f"| **whole study, this machine ({proj['cores']} cores)** | **{_h(proj['machine_s'])}** | "
            f"{_h(proj['raw_machine_s'])} |",
            "",
        ]
    else:
        lines += ["- the paper study's projection needs `+experiment=paper` rows with growing and grown "
                  "generations after generation 0", ""]
    if smoke:
        lines.append("- smoke mode: tiny runs; the numbers only show that every part works")
    return "\n".join(lines).rstrip() + "\n"


def run_all(configs: dict[str, list[str]], extra: list[str], verbose: bool = True) -> list[dict]:
    """Measure every configuration ({name: overrides}; ``extra`` after each's), one after another."""
    results = []
    for name, overrides in configs.items():
        m = measure([*overrides, *extra], name)
        if verbose:
            print(summary_line(m), flush=True)
        results.append(m)
    return results


def summary_line(m: dict) -> str:
    """One printed line per configuration."""
    return (f"whole run [{m['name']}]: {m['episodes']} episodes, framework {m['framework_s']:.2f} s, raw "
            f"{m['raw_s']:.2f} s, ratio {m['ratio']:.2f} (the framework's simulate calls "
            f"{m.get('sim_s', float('nan')):.2f} s); growing/grown framework {m['fw_growth']:.2f}, raw "
            f"{m['raw_growth']:.2f}, relative {m['growth_relative']:.2f}; same episodes: "
            f"{m['compared'] - m['differ']} of {m['compared']}")


def remembered(store: Path, new: list[dict]) -> list[dict]:
    """The measurements kept in ``store`` (JSON) with ``new`` in place of those of the same name.

    Several invocations (e.g. the long paper configurations on their own) then fill one table;
    each row keeps the command and load of the invocation that measured it.
    """
    import json

    kept = {m["name"]: m for m in (json.loads(store.read_text()) if store.exists() else [])}
    kept.update({m["name"]: m for m in new})
    store.write_text(json.dumps(list(kept.values()), indent=1) + "\n")
    return list(kept.values())


def write(out: Path, text: str) -> None:
    """Put ``text`` between this benchmark's markers in ``out`` (the rest of the file stays)."""
    write_section(out, BEGIN, END, f"{BEGIN}\n{text.rstrip()}\n{END}")


def main(argv: list[str] | None = None) -> None:
    """``python -m benchmarks.whole_run``: measure, print a line each, write results.md."""
    ap = argparse.ArgumentParser(prog="python -m benchmarks.whole_run", description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help=f"tiny runs ({' '.join(SMOKE)})")
    ap.add_argument("--config", action="append", default=None,
                    help="a configuration's overrides as one string (repeatable; default: " + "; ".join(CONFIGS) + ")")
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    ap.add_argument("overrides", nargs="*", help="overrides for every configuration (key=value)")
    args = ap.parse_args(argv)
    names = args.config or list(SMOKE_CONFIGS if args.smoke else CONFIGS)
    configs = {n: CONFIGS.get(n, shlex.split(n)) for n in names}
    extra = [*(SMOKE if args.smoke else []), *args.overrides]
    command = "python -m benchmarks.whole_run" + (" --smoke" if args.smoke else "")
    command += "".join(f" --config {shlex.quote(n)}" for n in (args.config or []))
    command += "".join(f" {o}" for o in args.overrides)
    results = run_all(configs, extra)
    for m in results:
        m["command"] = command
    if not args.smoke:
        results = remembered(args.out.with_name(STORE), results)
    commands = list(dict.fromkeys(m.get("command", command) for m in results))
    write(args.out, render(results, "; ".join(f"`{c}`" for c in commands), args.smoke, extra))
    print(f"wrote {args.out}", flush=True)


if __name__ == "__main__":
    main()
