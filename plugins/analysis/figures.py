"""The paper's figures with matplotlib (Agg: no display needed): Fig. 2, Fig. 3, Fig. 4."""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; a cluster node has no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from .runs import Run  # noqa: E402
from .tables import morph_order, setting_label  # noqa: E402


# Without a date and with a fixed salt for its element ids, an SVG (or PDF) drawn again from the
# same runs is the same file, so a regenerated report changes only what its data changed.
_NO_DATE = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}


def _save(fig, out: Path, stem: str, formats, dpi: int) -> list[Path]:
    paths = []
    for fmt in formats:
        path = out / f"{stem}.{fmt}"
        with plt.rc_context({"svg.hashsalt": "morphdev"}):
            fig.savefig(path, dpi=dpi, bbox_inches="tight", metadata=_NO_DATE.get(fmt))
        paths.append(path)
    plt.close(fig)
    return paths


def _stars(p: float, alpha: float) -> str:
    if p != p:  # NaN: the reference itself, or too few runs
        return ""
    return f"p={p:.3g}" + ("*" if p < alpha else "")


def _panels(n: int, width: float, height: float, **kw):
    """A grid of ``n`` axes (up to 3 a row), the figure and the flat list of the used axes."""
    cols = n if n <= 3 else math.ceil(math.sqrt(n))
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows), squeeze=False, **kw)
    flat = list(axes.flat)
    for ax in flat[n:]:
        ax.set_visible(False)
    return fig, flat[:n]


def _colors(settings, reference: int) -> dict:
    """One colour per growth setting, the same in every panel; the reference in black."""
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    growth = [s for s in sorted(settings) if s != reference]
    return {reference: "black", **{s: cycle[i % len(cycle)] for i, s in enumerate(growth)}}


def fig2(morph: str, families: dict[str, dict[int, list[Run]]], column: str, reference: int, out: Path,
         formats, dpi) -> list[Path]:
    """Fig. 2 as files (see :func:`fig2_figure`)."""
    return _save(fig2_figure(morph, families, column, reference), out, f"fig2_{morph}", formats, dpi)


def fig2_figure(morph: str, families: dict[str, dict[int, list[Run]]], column: str, reference: int):
    """Median over runs of the best fitness per generation, 25-75 % band, one line per setting.

    ``families`` maps a variant label to {until: runs}; one panel per variant, side by side
    on a shared y axis (a study without variant keys: one panel, titled as the paper's). A
    dashed line in a setting's colour marks the generation G where its growth ends (when
    that is within the runs' generations); generations are whole numbers on the x axis.
    """
    title = f"{morph}: best fitness per generation (median, 25-75 % band)"
    fig, axes = _panels(len(families), 7, 4.2, sharey=True)
    colors = _colors({u for cells in families.values() for u in cells}, reference)
    for ax, (label, cells) in zip(axes, families.items()):
        marked = False
        for until in sorted(cells):
            runs = [r for r in cells[until] if r.complete]
            if not runs:
                continue
            length = min(len(r.rows) for r in runs)
            curves = np.array([r.column(column)[:length] for r in runs])
            q25, median, q75 = np.percentile(curves, [25, 50, 75], axis=0)
            gens = np.arange(length)
            ended = "" if until == reference or until < length else f", grows past gen {length - 1}"
            ax.plot(gens, median, lw=1.6, label=f"{setting_label(until, reference)} (n={len(runs)}{ended})",
                    color=colors[until])
            ax.fill_between(gens, q25, q75, color=colors[until], alpha=0.18, lw=0)
            if until != reference and until < length:
                ax.axvline(until, color=colors[until], ls="--", lw=1.0, alpha=0.8)
                marked = True
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # generations are whole numbers
        ax.set(title=label or title, xlabel="generation", ylabel=f"{column} fitness (m)")
        ax.grid(alpha=0.3)
        handles, _ = ax.get_legend_handles_labels()
        if marked:
            handles.append(Line2D([], [], color="grey", ls="--", lw=1.0, label="growth ends (G)"))
        ax.legend(handles=handles, fontsize=8)
    if len(families) > 1 or next(iter(families), ""):
        fig.suptitle(title)
    return fig


def fig3(morph: str, stats: list[dict], families: dict[str, dict[int, np.ndarray]], reference: int, alpha: float,
         out: Path, formats, dpi) -> list[Path]:
    """Boxplots of the final best fitness per setting (whiskers 1.5 IQR, outliers as points).

    ``families`` maps a variant label to {until: final values}; one panel per variant on a
    shared y axis, each setting's p against that variant's reference on top.
    """
    title = f"{morph}: final best fitness (Mann-Whitney U vs reference, * p<{alpha})"
    shown = {v: cells for v, cells in families.items() if any(x.size for x in cells.values())}
    widest = max(sum(1 for x in cells.values() if x.size) for cells in shown.values())
    fig, axes = _panels(len(shown), 1.1 * widest + 2.5, 4.2, sharey=True)
    top = max(float(x.max()) for cells in shown.values() for x in cells.values() if x.size)
    for ax, (label, values) in zip(axes, shown.items()):
        settings = [s for s in sorted(values) if values[s].size]
        ax.boxplot([values[s] for s in settings], tick_labels=[setting_label(s, reference) for s in settings],
                   whis=1.5, showfliers=True, flierprops={"marker": "o", "markersize": 3})
        ax.margins(y=0.12)  # room above the boxes for the p-values
        p_by = {r["until"]: r["p"] for r in stats if r["morph"] == morph and r["variant"] == label}
        for i, s in enumerate(settings, start=1):
            ax.annotate(_stars(p_by.get(s, np.nan), alpha), (i, top), textcoords="offset points", xytext=(0, 6),
                        ha="center", fontsize=7)
        ax.set(title=label or title, ylabel="final best fitness (m)")
        ax.grid(alpha=0.3, axis="y")
    if len(shown) > 1 or next(iter(shown), ""):
        fig.suptitle(title)
    return _save(fig, out, f"fig3_{morph}", formats, dpi)


def fig4(end: dict, variants: list[str], out: Path, formats, dpi) -> list[Path]:
    """Fig. 4 as files (see :func:`fig4_figure`)."""
    return _save(fig4_figure(end, variants), out, "fig4", formats, dpi)


def fig4_figure(end: dict, variants: list[str]):
    """Fitness at the end of development, absolute (left) and as % of the run's final best (right).

    ``end`` maps (morph, variant, until) to (absolute array, relative array); one box per
    morphology beside each other for every growth setting, one row of panels per variant.
    The morphologies' legend sits below the panels, where it cannot cover a box.
    """
    morphs = morph_order(m for m, _, _ in end)
    variants = [v for v in variants if any(k[1] == v for k in end)]
    settings = sorted({u for _, _, u in end})
    width = 0.8 / max(len(morphs), 1)
    # the constrained layout keeps each row's titles clear of the labels above and makes room
    # for the legend outside the axes
    fig, grid = plt.subplots(len(variants), 2, figsize=(max(8, 1.6 * len(settings) + 4), 4.2 * len(variants) + 0.4),
                             squeeze=False, sharey="col", layout="constrained")
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    handles = {}
    for axes, variant in zip(grid, variants):
        for panel, (ax, label) in enumerate(zip(axes, ["best fitness at end of development (m)",
                                                       "% of the run's final best"])):
            for k, morph in enumerate(morphs):
                data = [(i, end[(morph, variant, s)][panel]) for i, s in enumerate(settings)
                        if (morph, variant, s) in end]
                data = [(i, v[~np.isnan(v)]) for i, v in data if np.any(~np.isnan(v))]
                if not data:
                    continue
                pos = [i + (k - (len(morphs) - 1) / 2) * width for i, _ in data]
                box = ax.boxplot([v for _, v in data], positions=pos, widths=width * 0.9, whis=1.5,
                                 patch_artist=True, manage_ticks=False, flierprops={"marker": "o", "markersize": 3})
                for patch in box["boxes"]:
                    patch.set(facecolor=colors[k % len(colors)], alpha=0.55)
                handles[morph] = Line2D([], [], marker="s", ls="", color=colors[k % len(colors)], label=morph)
            ax.set_xticks(range(len(settings)), [f"G={s}" for s in settings])
            ax.set(ylabel=label, xlabel="growth until generation G")
            if variant:
                ax.set_title(variant, fontsize=10)
            ax.grid(alpha=0.3, axis="y")
    fig.suptitle("Fitness at the generation where development ends")
    fig.legend(handles=list(handles.values()), loc="outside lower center", ncols=max(len(handles), 1), fontsize=8)
    return fig
