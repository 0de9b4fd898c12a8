"""Memory over a long run: the resident set of a 300-generation run, sampled every generation.

    python -m benchmarks.soak [--generations 300] [--out benchmarks/results.md] [overrides ...]

Runs twice, with the rerun recording (the default) and with ``record=false``, so that the
recorder's share shows. Each time it starts ``python -m morphdev`` (the default run unless
overrides say otherwise) in a temporary
directory, reads its one-line-per-generation progress from the pipe and, at each line, takes
the resident set size of the run's process and of its children (psutil). A leak shows as a
slope: the result is the least-squares slope of RSS over generations after the first 10
(start-up, imports and the engine's first compile are allowed to grow), in MB per 100
generations, beside RSS at a few generations. Writes its table into ``results.md`` between
markers of its own, one block per set of overrides (the rest of the file is left as it is).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil

from .report import write_section

MARK = "soak-benchmark"
WARMUP = 10


def rss_mb(proc: psutil.Process) -> float:
    """Resident set of ``proc`` and its live children, MB."""
    total = 0
    for p in [proc, *proc.children(recursive=True)]:
        try:
            total += p.memory_info().rss
        except psutil.Error:  # a child that just ended
            pass
    return total / 2**20


def soak(generations: int, overrides: list[str]) -> dict:
    """Run once; RSS (MB) at every finished generation, and the run's wall time."""
    with tempfile.TemporaryDirectory(prefix="morphdev-soak-") as tmp:
        cmd = [sys.executable, "-m", "morphdev", f"generations={generations}",
               f"hydra.run.dir={Path(tmp) / 'run'}", *overrides]
        t0 = time.perf_counter()
        child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                 env={**os.environ, "PYTHONUNBUFFERED": "1"})
        proc = psutil.Process(child.pid)
        rss = []
        for line in child.stdout:
            if line.split()[:1] == ["gen"]:
                rss.append(rss_mb(proc))
        if child.wait() != 0:
            raise SystemExit(f"the run failed ({child.returncode}): {' '.join(cmd)}")
        return {"rss": np.array(rss), "wall_s": time.perf_counter() - t0, "command": cmd}


def row(label: str, rss: np.ndarray, marks: list[int]) -> tuple[str, float, float]:
    """A table row; the slope after the warm-up (MB per 100 generations) and the share it adds."""
    gens = np.arange(1, len(rss) + 1)
    slope = np.polyfit(gens[WARMUP:], rss[WARMUP:], 1)[0] * 100
    share = slope * (len(rss) - WARMUP) / 100 / rss[WARMUP - 1] * 100
    cells = " | ".join(f"{rss[g - 1]:.0f}" for g in marks)
    return f"| {label} | {cells} | {slope:+.2f} | {share:.1f} % |", slope, share


def table(results: dict, generations: int, overrides: list[str]) -> str:
    n = min(len(r["rss"]) for r in results.values())
    marks = sorted({g for g in (1, WARMUP, 50, 100, 150, 200, 250, 300, n) if g <= n})
    lines = [
        f"## Memory over a {generations}-generation run",
        "",
        f"Command: `python -m benchmarks.soak --generations {generations}"
        + "".join(f" {o}" for o in overrides) + "`: the run `python -m morphdev "
        f"generations={generations}" + "".join(f" {o}" for o in overrides) + "`, with its recording and "
        "with `record=false`. RSS of the run's process and its children after each generation "
        f"(psutil), MB. Load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
        "wall " + ", ".join(f"{r['wall_s']:.0f} s" for r in results.values()) + ".",
        "",
        "| run | " + " | ".join(f"gen {g}" for g in marks) + f" | slope after gen {WARMUP} (MB / 100 gen) | added over the run |",
        "|---|" + "---|" * (len(marks) + 2),
    ]
    for label, r in results.items():
        lines.append(row(label, r["rss"], marks)[0])
    lines += ["", "*Added over the run*: the slope times the generations after the warm-up, as a share "
              f"of the RSS at generation {WARMUP}."]
    return "\n".join(lines)


def write(out: Path, text: str, overrides: list[str]) -> None:
    """Put ``text`` between this command's markers in ``out`` (one block per set of overrides)."""
    tag = " ".join([MARK, *overrides])
    begin, end = f"<!-- {tag} -->", f"<!-- /{tag} -->"
    write_section(out, begin, end, f"{begin}\n{text}\n{end}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generations", type=int, default=300)
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    ap.add_argument("overrides", nargs="*", help="more overrides for the run (key=value)")
    args = ap.parse_args()
    if args.generations <= WARMUP + 2:
        ap.error(f"--generations must be above {WARMUP + 2} (the slope starts after generation {WARMUP})")
    results = {"recording (default)": soak(args.generations, args.overrides),
               "`record=false`": soak(args.generations, [*args.overrides, "record=false"])}
    text = table(results, args.generations, args.overrides)
    print(text)
    write(args.out, text, args.overrides)


if __name__ == "__main__":
    main()
