"""The development curves of a study whose runs develop within their lifetimes.

A run of ``development=lifetime`` or ``evolved`` has history.csv columns
``dev_<value>_<statistic>`` (:mod:`morphdev.development`): the population's quartiles of
each individual's start, end and lifetime change. Drawn over generations per family
(morphology, variant, setting) they are the assimilation curve: an evolved development
assimilated into the genome shows as the change's median going to 0.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .runs import Run

PREFIX = "dev_"
# The population median of each development value, across the runs of one setting.
MEDIAN = "_median"


def columns(runs: list[Run]) -> list[str]:
    """The development columns any run's history holds, in a fixed order (none: [])."""
    seen = {k for r in runs for row in r.rows[:1] for k in row if k.startswith(PREFIX)}
    return sorted(seen)


def medians(runs: list[Run]) -> list[str]:
    """The development values whose population median the runs record (``dev_<value>_median``)."""
    return [c for c in columns(runs) if c.endswith(MEDIAN)]


def curves(runs: list[Run], column: str) -> np.ndarray:
    """[runs, generations] of ``column`` over the complete runs' common generations."""
    done = [r for r in runs if r.complete and column in r.rows[0]]
    if not done:
        return np.empty((0, 0))
    length = min(len(r.rows) for r in done)
    return np.array([r.column(column)[:length] for r in done])


def table(cells: dict, order: list[tuple[str, str]]) -> list[dict]:
    """Per family and setting: each development median at the first and the last generation
    (median over the runs), the rows of the report's development table."""
    rows = []
    for morph, label in order:
        for until in sorted(u for (m, v, u) in cells if (m, v) == (morph, label)):
            runs = cells[(morph, label, until)]
            for column in medians(runs):
                c = curves(runs, column)
                if not c.size:
                    continue
                first, last = np.median(c[:, 0]), np.median(c[:, -1])
                rows.append({"morph": morph, "variant": label, "until": until, "n": len(c),
                             "value": column[len(PREFIX):-len(MEDIAN)], "first": float(first), "last": float(last),
                             "generations": c.shape[1]})
    return rows


def figure(morph: str, lines: dict[str, list[Run]]):
    """One panel per development value: over generations, the median over runs of the
    population's median, 25-75 % band across runs, one line per group of runs (``lines``:
    label -> runs)."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    values = sorted({c for runs in lines.values() for c in medians(runs)})
    fig, axes = plt.subplots(1, len(values), figsize=(5.2 * len(values), 3.8), squeeze=False)
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, column in zip(axes[0], values):
        for i, (name, runs) in enumerate(lines.items()):
            c = curves(runs, column)
            if not c.size:
                continue
            q25, median, q75 = np.percentile(c, [25, 50, 75], axis=0)
            gens = np.arange(c.shape[1])
            ax.plot(gens, median, lw=1.5, color=cycle[i % len(cycle)], label=f"{name} (n={len(c)})")
            ax.fill_between(gens, q25, q75, color=cycle[i % len(cycle)], alpha=0.18, lw=0)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set(title=column[len(PREFIX):-len(MEDIAN)], xlabel="generation", ylabel="population median")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{morph}: development over generations (median over runs, 25-75 % band)")
    return fig


def family_lines(families: dict[str, dict[int, list[Run]]]) -> dict[str, list[Run]]:
    """The paper analyzer's families ({variant: {until: runs}}) as one line per (variant, setting)."""
    return {", ".join(x for x in (label, f"G = {until}") if x): runs
            for label, cells in families.items() for until, runs in sorted(cells.items())}


def report_lines(rows: list[dict], figures: list[str]) -> list[str]:
    """The report's section on development (nothing for a study without it)."""
    if not rows:
        return []
    lines = ["## Development over generations", "",
             "The population's median of each development value (history.csv's `dev_<value>_median`: the "
             "individuals' start, end and lifetime change |end - start|, in the morphology's growth quantity), "
             "median over the complete runs of each setting, at the first and the last generation. An evolved "
             "development that is assimilated shows as the change going to 0.", "",
             "| morph | variant | setting | n | value | first generation | last generation |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['morph']} | {r['variant']} | G = {r['until']} | {r['n']} | {r['value']} | "
                     f"{r['first']:.4f} | {r['last']:.4f} (gen {r['generations'] - 1}) |")
    lines.append("")
    for fig in figures:
        lines += [f"![{fig}]({fig})", ""]
    return lines
