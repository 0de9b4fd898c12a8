"""The study's numbers as rows: final fitness per run, stats per setting, fitness at the end of development."""
from __future__ import annotations

import csv
import math
from collections import defaultdict
from pathlib import Path

import numpy as np

from .runs import Run
from .stats import compare, describe, holm

PAPER_ORDER = ["quadruped", "hexapod", "octopod"]
STATS_FIELDS = ["morph", "until", "setting", "n", "excluded", "median", "q25", "q75",
                "u", "p", "p_holm", "a12", "significant"]
END_FIELDS = ["morph", "until", "seed", "run", "generation", "best_at_end", "final_best", "relative_pct"]


def morph_order(names) -> list[str]:
    """The paper's morphologies first (by leg count), then any other, by name."""
    names = set(names)
    return [m for m in PAPER_ORDER if m in names] + sorted(names - set(PAPER_ORDER))


def morph_rank(name: str) -> tuple:
    """Sort key: the paper's order, then by name."""
    return (PAPER_ORDER.index(name), "") if name in PAPER_ORDER else (len(PAPER_ORDER), name)


def setting_label(until: int, reference: int) -> str:
    return "reference" if until == reference else f"G={until}"


def by_cell(runs: list[Run]) -> dict[tuple[str, int], list[Run]]:
    """Runs grouped by (morphology, growth.until), every run (complete or not)."""
    cells: dict[tuple[str, int], list[Run]] = defaultdict(list)
    for run in runs:
        cells[(run.morph, run.until)].append(run)
    return cells


def final_values(runs: list[Run], column: str) -> list[float]:
    """The last generation's ``column`` of every complete run."""
    return [r.rows[-1][column] for r in runs if r.complete]


def stats_rows(runs: list[Run], column: str, reference: int, alpha: float) -> list[dict]:
    """Per morphology x setting: n, median, quartiles; against the reference U, p, Holm p, A12."""
    cells = by_cell(runs)
    rows = []
    for morph in morph_order(m for m, _ in cells):
        settings = sorted(u for m, u in cells if m == morph)
        ref = final_values(cells.get((morph, reference), []), column)
        block = []
        for until in settings:
            values = final_values(cells[(morph, until)], column)
            row = {"morph": morph, "until": until, "setting": setting_label(until, reference),
                   **describe(values), "excluded": sum(not r.complete for r in cells[(morph, until)])}
            if until != reference:
                c = compare(values, ref)
                row.update(u=c.u, p=c.p, a12=c.a12)
            else:
                row.update(u=math.nan, p=math.nan, a12=math.nan)
            block.append(row)
        for row, adjusted in zip(block, holm([r["p"] for r in block])):
            row["p_holm"] = float(adjusted)
            row["significant"] = bool(row["p"] < alpha) if not math.isnan(row["p"]) else ""
        rows.extend(block)
    return rows


def end_of_development(runs: list[Run], column: str, reference: int) -> tuple[list[dict], list[str]]:
    """Each complete growth run's fitness at generation ``until`` (fully grown) and % of its final.

    Returns the rows and notes on settings that end after the run's last generation.
    """
    rows, notes = [], set()
    for run in runs:
        if not run.complete or run.until == reference:
            continue
        if run.until >= len(run.rows):
            notes.add(f"{run.morph} G={run.until}: development ends after the last generation "
                      f"({len(run.rows)} generations); not in Fig. 4")
            continue
        at_end, final = run.rows[run.until][column], run.rows[-1][column]
        rows.append({"morph": run.morph, "until": run.until, "seed": run.seed, "run": run.run,
                     "generation": run.until, "best_at_end": at_end, "final_best": final,
                     "relative_pct": 100.0 * at_end / final if final != 0 else math.nan})
    rows.sort(key=lambda r: (morph_rank(r["morph"]), r["until"], r["seed"]))
    return rows, sorted(notes)


def group(rows: list[dict], key: str, value: str) -> dict:
    """{(morph, until): np.array of ``value``} from rows with a ``key`` column."""
    out: dict = defaultdict(list)
    for r in rows:
        out[(r["morph"], r[key])].append(r[value])
    return {k: np.asarray(v, dtype=float) for k, v in out.items()}


def write_csv(rows: list[dict], fields: list[str], path: Path) -> Path:
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=fields)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _cell(row.get(k, "")) for k in fields})
    return path


def _cell(value):
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.10g}"
    return value
