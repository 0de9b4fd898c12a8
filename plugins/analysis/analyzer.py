"""The paper's analysis (Figs. 2-4, Mann-Whitney U tests, claims) as an analyzer plugin."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from morphdev.analyze import Analyzer
from morphdev.config import ConfigError

from .config import PaperAnalyzerConfig


class PaperAnalyzer(Analyzer):
    """Reads sweep directories (or ``runs.csv`` files) and writes the paper's figures and tables.

    Writes into ``out_dir``: ``runs.csv``, ``stats.csv``, ``end_of_development.csv``,
    ``claims.csv``, ``report.md``, ``fig2_<morph>``, ``fig3_<morph>``, ``fig4`` (PNG + SVG).
    Runs are compared within their variant (``variants.py``): with variant keys every table
    gains a ``variant`` column and every figure one panel per variant.
    scipy and matplotlib are imported here, when it runs, not when the plugin loads.
    """

    config: PaperAnalyzerConfig

    def analyze(self, sweep_dir, out_dir: Path, log=print) -> list[Path]:
        """Analyze ``sweep_dir`` (a path, or a list of paths read as one study) into ``out_dir``."""
        from . import development, figures, tables
        from .claims import CLAIM_FIELDS, Claims
        from .report import render
        from .runs import CONFIG_NOTES, load_study, write_runs_csv

        cfg = self.config
        sources = [Path(sweep_dir)] if isinstance(sweep_dir, (str, Path)) else [Path(s) for s in sweep_dir]
        out_dir = Path(out_dir)
        if len(sources) == 1 and (sources[0] / ".hydra").is_dir():
            raise ConfigError(
                f"{sources[0]}: one run, with no reference to compare it against (the analysis compares each growth "
                f"setting with the reference growth.until={cfg.reference_until} over several seeds); analyze a sweep "
                "that holds both, e.g. the one python -m morphdev -m growth.until=0,60 'seed=range(5)' writes")
        study = load_study(sources, cfg.by, cfg.ignore, cfg.reference_until, cfg.fill)
        runs, keys = study.runs, study.keys
        where = ", ".join(map(str, sources))
        complete = [r for r in runs if r.complete]
        log(f"analyze: {len(runs)} runs in {where} ({len(complete)} complete, "
            f"{sum(r.status == 'incomplete' for r in runs)} incomplete, {sum(r.status == 'missing' for r in runs)} missing)")
        if not complete:
            raise ConfigError(f"{where}: none of its {len(runs)} runs is complete; nothing to compare")
        if keys:
            log(f"analyze: variants by {', '.join(keys)}: {'; '.join(tables.variant_order(runs))}")
        out_dir.mkdir(parents=True, exist_ok=True)
        written: list[Path] = []
        runs_csv = out_dir / "runs.csv"
        if any(s.is_file() and s.resolve() == runs_csv.resolve() for s in sources):
            log(f"analyze: reading {runs_csv}; leaving it as it is")
        else:
            write_runs_csv(runs, runs_csv, keys, study.setup)
            if study.notes:
                (out_dir / CONFIG_NOTES).write_text(json.dumps(study.notes, indent=1) + "\n")
                written.append(out_dir / CONFIG_NOTES)
        written.append(runs_csv)

        ref = cfg.reference_until
        cells = tables.by_cell(runs, ref)
        notes = study.notes + tables.borrowed(cells, ref)
        stats = tables.stats_rows(cells, cfg.fitness, ref, cfg.alpha)
        written.append(tables.write_csv(stats, tables.with_variant(tables.STATS_FIELDS, bool(keys)),
                                        out_dir / "stats.csv"))
        end_rows, end_notes = tables.end_of_development(runs, cfg.fitness, ref)
        notes += end_notes
        written.append(tables.write_csv(end_rows, tables.with_variant(tables.END_FIELDS, bool(keys)),
                                        out_dir / "end_of_development.csv"))

        fams = tables.families(cells)
        morphs = tables.morph_order(m for m, _ in fams)
        labels = [v for v in tables.variant_order(runs) if any(f[1] == v for f in fams)]
        finals = {k: np.asarray(tables.final_values(v, cfg.fitness)) for k, v in cells.items()}
        fig_files: list[Path] = []
        for morph in morphs:
            mine = {v: tables.family(cells, morph, v) for m, v in fams if m == morph}
            for label, settings in mine.items():
                log(f"analyze: {morph}{' ' + label if label else ''}: settings {sorted(settings)}")
            fig_files += figures.fig2(morph, mine, cfg.fitness, ref, out_dir, cfg.formats, cfg.dpi)
            values = {v: {u: finals[(morph, v, u)] for u in settings} for v, settings in mine.items()}
            if any(x.size for settings in values.values() for x in settings.values()):
                fig_files += figures.fig3(morph, stats, values, ref, cfg.alpha, out_dir, cfg.formats, cfg.dpi)
        if end_rows:
            absolute = tables.group(end_rows, "until", "best_at_end")
            relative = tables.group(end_rows, "until", "relative_pct")
            fig_files += figures.fig4({k: (absolute[k], relative[k]) for k in absolute}, labels, out_dir,
                                      cfg.formats, cfg.dpi)
        else:
            notes.append("no growth run reaches the end of its development: no Fig. 4")
        written += fig_files
        dev_rows = development.table(cells, fams)
        dev_files: list[Path] = []
        for morph in morphs:
            mine = {v: tables.family(cells, morph, v) for m, v in fams if m == morph}
            if any(r["morph"] == morph for r in dev_rows):
                dev_files += figures._save(development.figure(morph, development.family_lines(mine)), out_dir, f"development_{morph}",
                                           cfg.formats, cfg.dpi)
        written += dev_files

        # the fewest generations of a cell's complete runs: whether its growth ends within them
        generations = {k: min(len(r.rows) for r in rs if r.complete) for k, rs in cells.items()
                       if any(r.complete for r in rs)}
        claims = []
        for label in labels:
            # every claim within one variant: its own references, its own morphologies
            mine = Claims([r for r in stats if r["variant"] == label],
                          {(m, u): x for (m, v, u), x in finals.items() if v == label},
                          [r for r in end_rows if r["variant"] == label], ref, cfg.alpha, cfg.similar_pct,
                          {(m, u): g for (m, v, u), g in generations.items() if v == label}).rows()
            claims += [{"variant": label, **c} for c in mine]
        claim_fields = ["variant"] + CLAIM_FIELDS if keys else CLAIM_FIELDS
        written.append(tables.write_csv(claims, claim_fields, out_dir / "claims.csv"))
        pngs = [p.name for p in fig_files if p.suffix == ".png"] or [p.name for p in fig_files]
        report = render(runs=runs, stats=stats, claims=claims, notes=notes, figures=pngs,
                        config=cfg, morphs=morphs, keys=keys, variants=labels, config_notes=bool(study.notes),
                        setup=study.setup)
        if dev_rows:  # after the paper's sections: a study without development reads as before
            dev_pngs = [p.name for p in dev_files if p.suffix == ".png"] or [p.name for p in dev_files]
            report = report.rstrip("\n") + "\n\n" + "\n".join(development.report_lines(dev_rows, dev_pngs)) + "\n"
        (out_dir / "report.md").write_text(report)
        written.append(out_dir / "report.md")
        # Beside report.md, which stays what the runs' histories (a runs.csv) rewrite byte for byte.
        written += self._individuals(sources, runs, out_dir, log)
        for path in written:
            log(f"analyze: wrote {path}")
        return written

    def _individuals(self, sources: list[Path], runs: list, out_dir: Path, log) -> list[Path]:
        """Each source sweep's runs' lineage, network and species figures (setting
        ``individuals``), into ``out_dir/individuals``, and ``individuals.md`` showing them
        (nothing for sources without individuals.parquet files, e.g. a runs.csv)."""
        from .queries import draw_sweep, has_individuals

        cfg = self.config
        if cfg.individuals == "none":
            return []
        files: list[Path] = []
        lines: list[str] = []
        for source in sources:
            if not has_individuals(source):
                continue
            labels = {r.run: f"{r.morph}_until{r.until}_seed{r.seed}" + (f"_{r.variant_label}" if r.variant else "")
                      for r in runs}
            labels = {k: "".join(c if c.isalnum() or c in "._-" else "_" for c in v) for k, v in labels.items()}
            drawn, said = draw_sweep(source, out_dir / "individuals", labels, cfg.formats, cfg.dpi, log)
            files += drawn
            lines += said
        if not lines:
            return []
        page = out_dir / "individuals.md"
        page.write_text("# Individuals: lineages, networks, species\n\n" + "\n".join(lines).rstrip("\n") + "\n")
        return [*files, page]
