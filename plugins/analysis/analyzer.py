"""The paper's analysis (Figs. 2-4, Mann-Whitney U tests, claims) as an analyzer plugin."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from morphdev.analyzer import Analyzer
from morphdev.config import ConfigError

from .config import PaperAnalyzerConfig


class PaperAnalyzer(Analyzer):
    """Reads a sweep directory (or a ``runs.csv``) and writes the paper's figures and tables.

    Writes into ``out_dir``: ``runs.csv``, ``stats.csv``, ``end_of_development.csv``,
    ``claims.csv``, ``report.md``, ``fig2_<morph>``, ``fig3_<morph>``, ``fig4`` (PNG + SVG).
    scipy and matplotlib are imported here, when it runs, not when the plugin loads.
    """

    config: PaperAnalyzerConfig

    def analyze(self, sweep_dir: Path, out_dir: Path, log=print) -> list[Path]:
        from . import figures, tables
        from .claims import CLAIM_FIELDS, Claims
        from .report import render
        from .runs import find_runs, write_runs_csv

        cfg = self.config
        sweep_dir, out_dir = Path(sweep_dir), Path(out_dir)
        runs = find_runs(sweep_dir)
        complete = [r for r in runs if r.complete]
        log(f"analyze: {len(runs)} runs in {sweep_dir} ({len(complete)} complete, "
            f"{sum(r.status == 'incomplete' for r in runs)} incomplete, {sum(r.status == 'missing' for r in runs)} missing)")
        if not complete:
            raise ConfigError(f"{sweep_dir}: none of its {len(runs)} runs is complete; nothing to compare")
        out_dir.mkdir(parents=True, exist_ok=True)
        written: list[Path] = []
        runs_csv = out_dir / "runs.csv"
        if sweep_dir.is_file() and sweep_dir.resolve() == runs_csv.resolve():
            log(f"analyze: reading {runs_csv}; leaving it as it is")
        else:
            write_runs_csv(runs, runs_csv)
        written.append(runs_csv)

        stats = tables.stats_rows(runs, cfg.fitness, cfg.reference_until, cfg.alpha)
        written.append(tables.write_csv(stats, tables.STATS_FIELDS, out_dir / "stats.csv"))
        end_rows, notes = tables.end_of_development(runs, cfg.fitness, cfg.reference_until)
        written.append(tables.write_csv(end_rows, tables.END_FIELDS, out_dir / "end_of_development.csv"))

        cells = tables.by_cell(runs)
        morphs = tables.morph_order(m for m, _ in cells)
        finals = {k: np.asarray(tables.final_values(v, cfg.fitness)) for k, v in cells.items()}
        fig_files: list[Path] = []
        for morph in morphs:
            log(f"analyze: {morph}: settings {sorted(u for m, u in cells if m == morph)}")
            mine = {u: rs for (m, u), rs in cells.items() if m == morph}
            fig_files += figures.fig2(morph, mine, cfg.fitness, cfg.reference_until, out_dir, cfg.formats, cfg.dpi)
            values = {u: finals[(morph, u)] for u in mine}
            if any(v.size for v in values.values()):
                fig_files += figures.fig3(morph, stats, values, cfg.reference_until, cfg.alpha, out_dir,
                                          cfg.formats, cfg.dpi)
        if end_rows:
            absolute = tables.group(end_rows, "until", "best_at_end")
            relative = tables.group(end_rows, "until", "relative_pct")
            fig_files += figures.fig4({k: (absolute[k], relative[k]) for k in absolute}, out_dir, cfg.formats, cfg.dpi)
        else:
            notes.append("no growth run reaches the end of its development: no Fig. 4")
        written += fig_files

        claims = Claims(stats, finals, end_rows, cfg.reference_until, cfg.alpha, cfg.similar_pct).rows()
        written.append(tables.write_csv(claims, CLAIM_FIELDS, out_dir / "claims.csv"))
        pngs = [p.name for p in fig_files if p.suffix == ".png"] or [p.name for p in fig_files]
        report = render(runs=runs, stats=stats, claims=claims, notes=notes, figures=pngs,
                        config=cfg, morphs=morphs)
        (out_dir / "report.md").write_text(report)
        written.append(out_dir / "report.md")
        for path in written:
            log(f"analyze: wrote {path}")
        return written
