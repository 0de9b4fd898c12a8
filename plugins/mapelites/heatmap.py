"""``python -m morphdev_plugins.mapelites.heatmap <run or sweep dir> ... [--axes 0,1] [--format png]``

Draws what a quality-diversity user looks at, for each MAP-Elites run found (a run directory,
or every run under a sweep's): ``heatmap.<fmt>``, the final archive's best objective per
cell (pyribs' ``grid_archive_heatmap`` or ``cvt_archive_heatmap``); ``heatmaps.<fmt>``, the
archive at up to six of its snapshots (``archives/``) on one colour scale; ``qd.<fmt>``, the
QD score, coverage and best objective per generation (history.csv). With more than two
descriptors (a quadruped's four duty factors) the heatmaps show two of them (``--axes``),
each cell the best elite over the others, and ``parallel.<fmt>`` every elite over all of
them (pyribs' ``parallel_axes_plot``). The files go into each run's directory.
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from morphdev.config import ConfigError
from morphdev.exits import fail

from .files import read_archive
from .learner import ARCHIVE_FILE, SNAPSHOTS

SNAPSHOTS_SHOWN = 6


def ribs_archive(data: dict, axes: tuple[int, int] | None = None):
    """A pyribs archive holding ``data``'s elites (solutions left out), for pyribs' plots.

    ``axes``: only those two descriptors, each cell's best elite over the others (a grid of
    the archive's cells along them; a CVT archive's space on a 20 x 20 grid).
    """
    from ribs.archives import CVTArchive, GridArchive

    ranges = list(zip(map(float, data["lower"]), map(float, data["upper"])))
    measures = np.asarray(data["descriptors"], dtype=float)
    if axes is not None:
        ranges = [ranges[a] for a in axes]
        measures = measures[:, list(axes)]
        dims = [int(data["bins"][a]) for a in axes] if "bins" in data else [20, 20]
        archive = GridArchive(solution_dim=1, dims=dims, ranges=ranges)
    elif "bins" in data:
        archive = GridArchive(solution_dim=1, dims=[int(b) for b in data["bins"]], ranges=ranges)
    else:
        archive = CVTArchive(solution_dim=1, centroids=np.asarray(data["centroids"]), ranges=ranges)
    if len(measures):
        archive.add(np.zeros((len(measures), 1)), np.asarray(data["objective"], dtype=float), measures)
    return archive


def draw_archive(ax, data: dict, axes: tuple[int, int], vmin=None, vmax=None, cbar="auto") -> None:
    """One heatmap of ``data`` on ``ax`` with pyribs' helpers, labelled with the descriptors."""
    from ribs.visualize import cvt_archive_heatmap, grid_archive_heatmap

    dims = len(data["names"])
    if dims == 1:
        grid_archive_heatmap(ribs_archive(data), ax=ax, vmin=vmin, vmax=vmax, cbar=cbar)
        ax.set_xlabel(data["names"][0])
        return
    project = dims > 2 or tuple(axes) != (0, 1)
    archive = ribs_archive(data, tuple(axes) if project else None)
    if "bins" in data or project:
        grid_archive_heatmap(archive, ax=ax, vmin=vmin, vmax=vmax, cbar=cbar)
    else:
        cvt_archive_heatmap(archive, ax=ax, vmin=vmin, vmax=vmax, cbar=cbar)
    ax.set_xlabel(data["names"][axes[0]])
    ax.set_ylabel(data["names"][axes[1]])


def history(run: Path) -> dict[str, np.ndarray]:
    """history.csv's columns as float arrays."""
    with open(run / "history.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) if r[k] not in ("", None) else np.nan for r in rows]) for k in rows[0]}


def draw_run(run: Path, axes: tuple[int, int], fmt: str) -> list[Path]:
    """Every figure of one run (module docstring); the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = read_archive(run / ARCHIVE_FILE)
    dims = len(data["names"])
    if dims > 1 and not all(0 <= a < dims for a in axes) or axes[0] == axes[1]:
        raise ConfigError(f"--axes {axes[0]},{axes[1]}: two different descriptors of 0..{dims - 1} "
                          f"({', '.join(data['names'])})")
    written = []
    title = f"{run.name}: {len(data['cell'])} elites"

    fig, ax = plt.subplots(figsize=(6, 5))
    draw_archive(ax, data, axes)
    ax.set_title(f"{title}, best objective per cell (m)")
    written.append(_save(fig, run / f"heatmap.{fmt}"))

    snaps = sorted((run / SNAPSHOTS).glob("gen_*.npz"))
    if snaps:
        pick = [snaps[int(round(i))] for i in np.linspace(0, len(snaps) - 1, min(SNAPSHOTS_SHOWN, len(snaps)))]
        pick = list(dict.fromkeys(pick))
        shots = [read_archive(p) for p in pick]
        values = np.concatenate([s["objective"] for s in shots]) if shots else np.array([0.0])
        vmin, vmax = (float(values.min()), float(values.max())) if len(values) else (None, None)
        fig, axs = plt.subplots(1, len(shots), figsize=(4 * len(shots), 3.6), squeeze=False)
        for ax, shot, path in zip(axs[0], shots, pick):
            draw_archive(ax, shot, axes, vmin=vmin, vmax=vmax, cbar="auto" if ax is axs[0][-1] else None)
            ax.set_title(f"generation {int(path.stem.split('_')[1])}: {len(shot['cell'])} elites")
        fig.suptitle(f"{run.name}: the archive over the generations (best objective, m)")
        written.append(_save(fig, run / f"heatmaps.{fmt}"))

    if dims > 2:
        from ribs.visualize import parallel_axes_plot

        fig, ax = plt.subplots(figsize=(9, 5))
        parallel_axes_plot(ribs_archive(data), ax=ax, measure_order=[(i, n) for i, n in enumerate(data["names"])],
                           cbar_kwargs={"pad": 0.12})
        # tight_layout would squeeze pyribs' twin axes onto its colour bar
        fig.suptitle(f"{title} over every descriptor (colour: objective, m)")
        written.append(_save(fig, run / f"parallel.{fmt}", tight=False))

    h = history(run)
    fig, axs = plt.subplots(1, 3, figsize=(13, 3.4))
    for ax, key, label in zip(axs, ("qd_score", "coverage", "archive_best"),
                              ("QD score (m)", "coverage", "best objective in the archive (m)")):
        ax.plot(h["generation"], h[key])
        ax.set_xlabel("generation")
        ax.set_ylabel(label)
    fig.suptitle(f"{run.name}: quality diversity per generation")
    written.append(_save(fig, run / f"qd.{fmt}"))
    return written


def _save(fig, path: Path, tight: bool = True) -> Path:
    import matplotlib.pyplot as plt

    if tight:
        fig.tight_layout()
    # no date in the file's metadata: a figure drawn again from the same run is the same file
    fig.savefig(path, metadata={"Date": None} if path.suffix == ".svg" else {"Software": None})
    plt.close(fig)
    return path


def runs_under(path: Path) -> list[Path]:
    """``path`` itself if it holds an archive, else every run below it that does."""
    if (path / ARCHIVE_FILE).exists():
        return [path]
    return sorted(p.parent for p in path.rglob(ARCHIVE_FILE))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m morphdev_plugins.mapelites.heatmap",
                                     description=__doc__.split("\n\n")[1])
    parser.add_argument("dirs", nargs="+", type=Path, help="MAP-Elites run directories, or sweeps holding them")
    parser.add_argument("--axes", default="0,1", help="the two descriptors the heatmaps show (indices), e.g. 0,3")
    parser.add_argument("--format", default="png", choices=["png", "svg", "pdf"], help="the figures' file format")
    args = parser.parse_args(argv)
    try:
        axes = tuple(int(a) for a in args.axes.split(","))
    except ValueError:
        fail(f"--axes {args.axes}: two descriptor indices, e.g. 0,1")
    if len(axes) != 2:
        fail(f"--axes {args.axes}: two descriptor indices, e.g. 0,1")
    runs = [r for d in args.dirs for r in runs_under(d)]
    if not runs:
        fail(f"{', '.join(map(str, args.dirs))}: no MAP-Elites run ({ARCHIVE_FILE}) there")
    for run in runs:
        try:
            for path in draw_run(run, axes, args.format):
                print(path)
        except ConfigError as err:
            fail(str(err))
    return 0


if __name__ == "__main__":
    sys.exit(main())
