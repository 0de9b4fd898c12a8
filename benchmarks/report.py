"""Turn the benchmark's measurements into ``results.md`` (tables with the targets)."""
from __future__ import annotations

TARGET_RATIO = 0.9  # framework >= 0.9 x raw
TARGET_SCALING = 0.95  # framework's 2-worker scaling >= 0.95 x the engine's own
TARGET_OUTSIDE = 0.05  # outside-simulation share < 5 %
TARGET_DEFAULT_S = 100.0  # python -m morphdev <= 100 s


def mark(ok: bool) -> str:
    return "pass" if ok else "**miss**"


def spread(times: list[float]) -> float:
    """(slowest - fastest) / fastest over the repeats: how noisy a measurement was."""
    return (max(times) - min(times)) / min(times) if len(times) > 1 else 0.0


def limit(raw: dict, cores: int) -> tuple[str, float]:
    """The fastest raw loop using ``cores`` cores: (label, episodes/s)."""
    options = {k: v["eps"] for k, v in raw.items() if v["cores"] == cores}
    best = max(options, key=options.get)
    return best, options[best]


def engine_tables(combo: dict) -> list[str]:
    """The rows of one engine x morphology: raw loops, then every evaluator against its limit."""
    raw, fw = combo["raw"], combo["framework"]
    lines = [
        f"### {combo['engine']} / {combo['morph']} ({combo['episodes']} episodes, stage {combo['stage']}, "
        f"{combo['repeats']} repeats, best of)",
        "",
        "| measurement | cores | episodes/s | spread | limit (raw, same cores) | b/a | >= 0.9 | RSS main + workers (MB) | same fitness as serial |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in raw.items():
        lines.append(f"| raw: {name} | {r['cores']} | {r['eps']:.1f} | {spread(r['times']):.0%} | | | | | |")
    for name, r in fw.items():
        lim_name, lim = limit(raw, r["cores"])
        ratio = r["eps"] / lim
        default = " (default)" if name == combo.get("default") else ""
        lines.append(
            f"| {name}{default} | {r['cores']} | {r['eps']:.1f} | {spread(r['times']):.0%} | {lim:.1f} ({lim_name}) | "
            f"{ratio:.2f} | {mark(ratio >= TARGET_RATIO)} | {r['rss_main']:.0f} + {r['rss_workers']:.0f} | {r['same']} |")
    lines.append("")
    return lines


def scaling_rows(combo: dict) -> list[str]:
    """1 vs 2 workers/threads of each evaluator against the engine's own 2-process scaling."""
    raw, fw = combo["raw"], combo["framework"]
    own = raw["2 processes"]["eps"] / raw[combo["single"]]["eps"]
    rows = []
    for kind in ("batched", "pool"):
        one, two = fw.get(f"{kind} x1"), fw.get(f"{kind} x2")
        if one is None or two is None:
            continue
        s = two["eps"] / one["eps"]
        rows.append(f"| {combo['engine']} | {combo['morph']} | {kind} | {one['eps']:.1f} | {two['eps']:.1f} | {s:.2f} | "
                    f"{own:.2f} | {s / own:.2f} | {mark(s / own >= TARGET_SCALING)} |")
    if "rollout 2 threads" in raw:
        rs = raw["rollout 2 threads"]["eps"] / raw["rollout 1 thread"]["eps"]
        rows.append(f"| {combo['engine']} | {combo['morph']} | raw mujoco.rollout 1 -> 2 threads | "
                    f"{raw['rollout 1 thread']['eps']:.1f} | {raw['rollout 2 threads']['eps']:.1f} | {rs:.2f} | "
                    f"{own:.2f} | {rs / own:.2f} | |")
    return rows


def generation_table(g: dict) -> list[str]:
    lines = [
        f"Run: default config (quadruped, NEAT population {g['population']}, sim={g['sim']}, evaluator "
        f"{g['evaluator']}, rerun recording on as by default), {g['generations']} generations through "
        f"`run_experiment` (growth stages {g['first_stages']}). Shares are over the {g['steady']} steady "
        f"generations after the first; the first took {g['first_extra_s']:.2f} s more (worker start, model "
        "compile, the recorder's import).",
        "",
        "| part | s per generation | share |",
        "|---|---|---|",
    ]
    for name, s in g["parts"].items():
        lines.append(f"| {name} | {s / g['steady']:.4f} | {s / g['wall_s']:.1%} |")
    share = g["outside_share"]
    lines += [
        f"| **outside simulation** | {g['outside_per_generation_s']:.4f} | **{share:.1%}** "
        f"({mark(share < TARGET_OUTSIDE)}, target < 5 %) |",
        "",
    ]
    return lines


def render(results: dict) -> str:
    """The whole results.md."""
    meta = results["meta"]
    out = [
        "# Benchmark results",
        "",
        f"Command: `{meta['command']}` ({meta['mode']} mode). Machine: {meta['cores']} cores given to the "
        f"process, Python {meta['python']}, {meta['versions']}. Load average before / after: "
        f"{meta['load_before']} / {meta['load_after']} (other engineers share these cores: numbers are the best "
        "of the repeats; *spread* is (slowest - fastest) / fastest).",
        "",
        "Targets: framework >= 0.9 x raw with the same cores; 2 workers/threads >= 0.95 x the "
        "engine's own 2-process scaling (measured in the same run); outside-simulation share < 5 %; "
        "default run (`python -m morphdev`) <= 100 s.",
        "",
        "## Episodes/s: raw engine loops (a) and the framework's evaluators (b), ratio b/a (c), memory (e)",
        "",
        "Raw loops run the same targets on the backend's compiled model with only the engine calls "
        "(benchmarks/raw.py); framework rows time `Evaluator.evaluate` (control generation, simulation, "
        "fitness) after a warm-up generation that starts workers and compiles the model. RSS is measured after "
        "the row (main includes every engine loaded so far).",
        "",
    ]
    for combo in results["combos"]:
        out += engine_tables(combo)
    out += [
        "## 1 vs 2 workers/threads (d)",
        "",
        "| engine | morph | evaluator | 1 worker eps/s | 2 workers eps/s | scaling | engine's own 2-process scaling | relative | >= 0.95 |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for combo in results["combos"]:
        out += scaling_rows(combo)
    out.append("")
    for note in results.get("skipped", []):
        out.append(f"- skipped: {note}")
    g = results.get("generation")
    if g:
        out += ["", "## Share of a generation outside simulation (f)", ""] + generation_table(g)
        proj = results["projection"]
        out += [
            "## Default run (`python -m morphdev`: quadruped, 50 x 300, MuJoCo)",
            "",
            f"- projected: {proj['projected_s']:.0f} s -> {mark(proj['projected_s'] <= TARGET_DEFAULT_S)}: setup "
            f"{g['setup_s']:.1f} s + first-generation extra {g['first_extra_s']:.1f} s + 300 x outside simulation "
            f"{g['outside_per_generation_s'] * 1000:.0f} ms + simulation: 60 growing generations at the measured "
            f"{g['sim_per_generation_s']:.3f} s and 240 full-grown ones at the default evaluator's quadruped rate "
            f"({proj['eps']:.1f} episodes/s above, {g['population'] / proj['eps']:.3f} s).",
        ]
        for line in results.get("default_run", []):
            out.append(f"- {line}")
        out.append("")
    peak = results.get("peak")
    if peak:
        out += [f"Peak RSS (ru_maxrss): this process {peak['self_mb']:.0f} MB, largest reaped child "
                f"{peak['children_mb']:.0f} MB.", ""]
    for note in results.get("notes", []):
        out.append(f"- {note}")
    return "\n".join(out).rstrip() + "\n"


def summary_line(combo: dict) -> str:
    """One printed line per engine x morphology."""
    cells = [f"{k} {v['eps']:.1f}" for k, v in {**combo["raw"], **combo["framework"]}.items()]
    return f"{combo['engine']:8s} {combo['morph']:9s} " + " | ".join(cells)



def write_section(path, begin: str, end: str, section: str) -> None:
    """Put ``section`` (which starts with ``begin`` and ends with ``end``) into the file at
    ``path`` in place of the text between those markers, or at the end if they are not there;
    the rest of the file is left as it is, so each benchmark keeps its own part of results.md."""
    from pathlib import Path

    path = Path(path)
    text = path.read_text() if path.exists() else ""
    if begin in text and end in text:
        head, rest = text.split(begin, 1)
        text = head + section + rest.split(end, 1)[1]
    else:
        text = text.rstrip("\n") + "\n\n" + section + "\n"
    path.write_text(text)
