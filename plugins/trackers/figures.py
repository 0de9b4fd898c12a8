"""The figures a tracker stores at a run's end, as PNG bytes (matplotlib, no display).

``run.png``: the fitness over generations (best, best so far, median and its 25-75 % band)
above the body's growth quantity. Any PNG another plugin left in the run directory is
stored beside it.
"""
from __future__ import annotations

import io
from pathlib import Path


def run_figure(rows: list[dict], quantity: str) -> bytes:
    """The run's fitness and growth over its generations, as a PNG."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    g = [r["generation"] for r in rows]
    fig = Figure(figsize=(7, 5.2))
    FigureCanvasAgg(fig)
    fit, body = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    fit.fill_between(g, [r["q25"] for r in rows], [r["q75"] for r in rows], alpha=0.25, color="tab:blue",
                     label="25-75 %", linewidth=0)
    fit.plot(g, [r["median"] for r in rows], color="tab:blue", label="median")
    fit.plot(g, [r["best"] for r in rows], color="tab:orange", label="best")
    fit.plot(g, [r["best_ever"] for r in rows], color="black", linestyle="--", label="best so far")
    fit.set_ylabel("fitness (m)")
    fit.legend(loc="upper left", fontsize="small")
    body.plot(g, [r[quantity] for r in rows], color="tab:green")
    body.set_ylabel(quantity)
    body.set_xlabel("generation")
    fig.tight_layout()
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=100)
    return out.getvalue()


def figures(rows: list[dict], quantity: str, run_dir: Path) -> dict[str, bytes]:
    """File name -> PNG: the run's own figure (if it has rows) and the PNGs in ``run_dir``."""
    out = {path.name: path.read_bytes() for path in sorted(Path(run_dir).glob("*.png"))}
    if rows:
        out["run.png"] = run_figure(rows, quantity)
    return out
