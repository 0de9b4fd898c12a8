"""The study's numbers as rows: final fitness per run, stats per setting, fitness at the end of development.

Cells are keyed ``(morph, variant, until)``, ``variant`` being the run's variant label (empty
in a study without variant keys); a *family* is one ``(morph, variant)``: its own reference,
its own Holm correction.
"""
from __future__ import annotations

import csv
import math
from collections import defaultdict
from pathlib import Path

import numpy as np

from .runs import Run
from .stats import compare, describe, holm
from .variants import is_growth, natural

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
    """``reference`` or ``G=<until>``."""
    return "reference" if until == reference else f"G={until}"


def with_variant(fields: list[str], variants: bool) -> list[str]:
    """``fields`` with a ``variant`` column after ``morph`` when the study has variant keys."""
    return fields[:1] + ["variant"] + fields[1:] if variants else list(fields)


def variant_order(runs: list[Run]) -> list[str]:
    """The variant labels, ordered by their values (numbers by value)."""
    first = {}
    for run in runs:
        first.setdefault(run.variant_label, tuple(natural(v) for v in run.variant.values()))
    return sorted(first, key=first.get)


def by_cell(runs: list[Run], reference: int | None = None) -> dict[tuple[str, str, int], list[Run]]:
    """Runs grouped by (morphology, variant, growth.until), every run (complete or not).

    With ``reference`` given, a family without reference runs of its own takes those of the
    same morphology whose variant differs only in growth keys (``growth=none`` runs against
    ``growth=sigmoid``, say: the reference grows nothing, so its schedule is moot); a family
    of reference runs only that lent them is not a family of its own.
    """
    cells: dict[tuple[str, str, int], list[Run]] = defaultdict(list)
    for run in runs:
        cells[(run.morph, run.variant_label, run.until)].append(run)
    if reference is None:
        return cells
    lent = set()
    for morph, label in sorted({(m, v) for m, v, _ in cells}):
        if (morph, label, reference) in cells:
            continue
        mine = next(r for (m, v, _), rs in cells.items() if (m, v) == (morph, label) for r in rs)
        refs = [r for r in runs if r.morph == morph and r.until == reference and _fixed(r) == _fixed(mine)]
        if refs:
            cells[(morph, label, reference)] = refs
            lent |= {(morph, r.variant_label) for r in refs}
    for morph, label in lent:
        if all(u == reference for m, v, u in cells if (m, v) == (morph, label)):
            del cells[(morph, label, reference)]
    return cells


def _fixed(run: Run) -> tuple:
    return tuple((k, v) for k, v in run.variant.items() if not is_growth(k))


def families(cells: dict) -> list[tuple[str, str]]:
    """The (morph, variant) families of ``cells`` in the report's order."""
    labels = {v for _, v, _ in cells}
    order = variant_order([r for rs in cells.values() for r in rs])
    rank = {v: i for i, v in enumerate(order + sorted(labels - set(order)))}
    return sorted({(m, v) for m, v, _ in cells}, key=lambda f: (morph_rank(f[0]), rank[f[1]]))


def family(cells: dict, morph: str, label: str) -> dict[int, list[Run]]:
    """{until: runs} of one family."""
    return {u: rs for (m, v, u), rs in cells.items() if (m, v) == (morph, label)}


def borrowed(cells: dict, reference: int) -> list[str]:
    """Notes on the families whose reference runs are another variant's (see :func:`by_cell`)."""
    notes = []
    for morph, label in families(cells):
        refs = cells.get((morph, label, reference), [])
        others = sorted({r.variant_label for r in refs} - {label})
        if others:
            notes.append(f"{morph} {label}: no reference of its own; its reference is {'; '.join(others)} "
                         "(the same but for the growth schedule)")
    return notes


def final_values(runs: list[Run], column: str) -> list[float]:
    """The last generation's ``column`` of every complete run."""
    return [r.rows[-1][column] for r in runs if r.complete]


def stats_rows(cells: dict, column: str, reference: int, alpha: float) -> list[dict]:
    """Per family x setting: n, median, quartiles; against the family's reference U, p, Holm p, A12.

    ``cells`` as from :func:`by_cell`. Holm corrects over the growth settings of one family.
    """
    rows = []
    for morph, label in families(cells):
        mine = family(cells, morph, label)
        ref = final_values(mine.get(reference, []), column)
        block = []
        for until in sorted(mine):
            values = final_values(mine[until], column)
            row = {"morph": morph, "variant": label, "until": until, "setting": setting_label(until, reference),
                   **describe(values), "excluded": sum(not r.complete for r in mine[until])}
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
            where = f"{run.morph} {run.variant_label + ' ' if run.variant_label else ''}G={run.until}"
            notes.add(f"{where}: development ends after the last generation "
                      f"({len(run.rows)} generations); not in Fig. 4")
            continue
        at_end, final = run.rows[run.until][column], run.rows[-1][column]
        rows.append({"morph": run.morph, "variant": run.variant_label, "until": run.until, "seed": run.seed,
                     "run": run.run, "generation": run.until, "best_at_end": at_end, "final_best": final,
                     "relative_pct": 100.0 * at_end / final if final != 0 else math.nan})
    rank = {v: i for i, v in enumerate(variant_order(runs))}
    rows.sort(key=lambda r: (morph_rank(r["morph"]), rank[r["variant"]], r["until"], r["seed"]))
    return rows, sorted(notes)


def group(rows: list[dict], key: str, value: str) -> dict:
    """{(morph, variant, until): np.array of ``value``} from rows with a ``key`` column."""
    out: dict = defaultdict(list)
    for r in rows:
        out[(r["morph"], r.get("variant", ""), r[key])].append(r[value])
    return {k: np.asarray(v, dtype=float) for k, v in out.items()}


def write_csv(rows: list[dict], fields: list[str], path: Path) -> Path:
    """``rows`` as CSV with ``fields`` as columns (floats with 10 significant digits, NaN empty)."""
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
