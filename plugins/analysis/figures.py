"""The paper's figures with matplotlib (Agg: no display needed): Fig. 2, Fig. 3, Fig. 4."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; a cluster node has no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .runs import Run  # noqa: E402
from .tables import morph_order, setting_label  # noqa: E402


def _save(fig, out: Path, stem: str, formats, dpi: int) -> list[Path]:
    paths = []
    for fmt in formats:
        path = out / f"{stem}.{fmt}"
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
        paths.append(path)
    plt.close(fig)
    return paths


def _stars(p: float, alpha: float) -> str:
    if p != p:  # NaN: the reference itself, or too few runs
        return ""
    return f"p={p:.3g}" + ("*" if p < alpha else "")


def fig2(morph: str, cells: dict[int, list[Run]], column: str, reference: int, out: Path, formats, dpi) -> list[Path]:
    """Median over runs of the best fitness per generation, 25-75 % band, one line per setting."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for until in sorted(cells):
        runs = [r for r in cells[until] if r.complete]
        if not runs:
            continue
        length = min(len(r.rows) for r in runs)
        curves = np.array([r.column(column)[:length] for r in runs])
        q25, median, q75 = np.percentile(curves, [25, 50, 75], axis=0)
        gens = np.arange(length)
        line, = ax.plot(gens, median, lw=1.6, label=f"{setting_label(until, reference)} (n={len(runs)})",
                        color="black" if until == reference else None)
        ax.fill_between(gens, q25, q75, color=line.get_color(), alpha=0.18, lw=0)
    ax.set(title=f"{morph}: best fitness per generation (median, 25-75 % band)", xlabel="generation",
           ylabel=f"{column} fitness (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, out, f"fig2_{morph}", formats, dpi)


def fig3(morph: str, stats: list[dict], values: dict[int, np.ndarray], reference: int, alpha: float,
         out: Path, formats, dpi) -> list[Path]:
    """Boxplots of the final best fitness per setting (whiskers 1.5 IQR, outliers as points)."""
    settings = [s for s in sorted(values) if values[s].size]
    fig, ax = plt.subplots(figsize=(1.1 * len(settings) + 2.5, 4.2))
    ax.boxplot([values[s] for s in settings], tick_labels=[setting_label(s, reference) for s in settings],
               whis=1.5, showfliers=True, flierprops={"marker": "o", "markersize": 3})
    ax.margins(y=0.12)  # room above the boxes for the p-values
    p_by = {r["until"]: r["p"] for r in stats if r["morph"] == morph}
    top = max(float(values[s].max()) for s in settings)
    for i, s in enumerate(settings, start=1):
        ax.annotate(_stars(p_by.get(s, np.nan), alpha), (i, top), textcoords="offset points", xytext=(0, 6),
                    ha="center", fontsize=7)
    ax.set(title=f"{morph}: final best fitness (Mann-Whitney U vs reference, * p<{alpha})",
           ylabel="final best fitness (m)")
    ax.grid(alpha=0.3, axis="y")
    return _save(fig, out, f"fig3_{morph}", formats, dpi)


def fig4(end: dict, out: Path, formats, dpi) -> list[Path]:
    """Fitness at the end of development, absolute (left) and as % of the run's final best (right).

    ``end`` maps (morph, until) to (absolute array, relative array); one box per morphology
    beside each other for every growth setting.
    """
    morphs = morph_order(m for m, _ in end)
    settings = sorted({u for _, u in end})
    width = 0.8 / max(len(morphs), 1)
    fig, axes = plt.subplots(1, 2, figsize=(max(8, 1.6 * len(settings) + 4), 4.2))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for panel, (ax, label) in enumerate(zip(axes, ["best fitness at end of development (m)",
                                                   "% of the run's final best"])):
        for k, morph in enumerate(morphs):
            data = [(i, end[(morph, s)][panel]) for i, s in enumerate(settings) if (morph, s) in end]
            data = [(i, v[~np.isnan(v)]) for i, v in data if np.any(~np.isnan(v))]
            if not data:
                continue
            pos = [i + (k - (len(morphs) - 1) / 2) * width for i, _ in data]
            box = ax.boxplot([v for _, v in data], positions=pos, widths=width * 0.9, whis=1.5, patch_artist=True,
                             manage_ticks=False, flierprops={"marker": "o", "markersize": 3})
            for patch in box["boxes"]:
                patch.set(facecolor=colors[k % len(colors)], alpha=0.55)
            ax.plot([], [], "s", color=colors[k % len(colors)], label=morph)
        ax.set_xticks(range(len(settings)), [f"G={s}" for s in settings])
        ax.set(ylabel=label, xlabel="growth until generation G")
        ax.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=8)
    fig.suptitle("Fitness at the generation where development ends")
    return _save(fig, out, "fig4", formats, dpi)
