"""``python -m morphdev.analyze <sources> --analyzer conditions``: a study of named conditions.

The paper's analyzer compares growth settings (``growth.until``) within each variant. A study
of developments compares *conditions* instead, each a variant (its development, and any
other key that differs) at one growth setting: the reference (the paper's G = 0), the
paper's schedule (G = 60), evolved and lifetime developments. Every condition is compared
with the reference and with the baseline (the paper's best setting), two-sided Mann-Whitney
U, Holm-corrected within each of the two families, Vargha-Delaney A12; the fitness curves,
the final fitness per condition and, for the conditions that develop within the lifetime,
the development over generations. Only complete runs enter; the others are listed.

A condition's name is its variant (``development=evolved_static``), with ``G = <until>``
added where its variant was run at several growth settings (``development=schedule, G = 0``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from morphdev.analyze import Analyzer
from morphdev.config import ConfigError, bounded

from .variants import DEFAULT_IGNORE

FIELDS = ["condition", "n", "excluded", "median", "q25", "q75",
          "u_ref", "p_ref", "p_ref_holm", "a12_ref", "u_base", "p_base", "p_base_holm", "a12_base"]


@dataclass
class ConditionsConfig:
    """Which conditions are the reference and the baseline, and how runs are read."""

    reference: str = bounded("development=schedule, G = 0", help="the condition every other is compared with "
                             "(its name as the report lists it)")
    baseline: str = bounded("development=schedule, G = 60", help="the second comparison, e.g. the paper's best "
                            "setting (empty or absent: none)")
    by: list = bounded(["development"], help="variant keys: what tells the conditions apart besides growth.until")
    fill: dict = bounded({"development": "schedule"}, help="values of keys for runs whose source does not record "
                         "them (runs made before developments were a group are the paper's)")
    ignore: list = bounded(list(DEFAULT_IGNORE), help="keys never taken as variant keys")
    alpha: float = bounded(0.05, gt=0.0, lt=1.0, help="significance level")
    fitness: str = bounded("best", choices=["best", "best_ever"], help="history column compared at the last generation")
    columns: list = bounded([], help="more history columns compared the same way at the last generation, a table, a "
                            "curve and a stats_<column>.csv each (e.g. [qd_score, coverage] of learner=mapelites)")
    robustness: str = bounded("", help="a CSV of python -m morphdev.robustness over these runs; copied into the "
                              "output folder as robustness.csv with each run's condition (that file is read when "
                              "the report is regenerated)")
    formats: list = bounded(["png", "svg"], help="figure formats")
    dpi: int = bounded(120, ge=50, le=600, help="PNG resolution")


def conditions(runs) -> dict[str, list]:
    """Runs by condition name, in a stable order (variants as listed, settings ascending)."""
    settings: dict[str, set] = {}
    for r in runs:
        settings.setdefault(r.variant_label, set()).add(r.until)
    out: dict[str, list] = {}
    for r in sorted(runs, key=lambda r: (r.variant_label, r.until)):
        name = r.variant_label if len(settings[r.variant_label]) == 1 else f"{r.variant_label}, G = {r.until}"
        out.setdefault(name or f"G = {r.until}", []).append(r)
    return out


class ConditionsAnalyzer(Analyzer):
    """See the module docstring; writes runs.csv, stats.csv, report.md and the figures."""

    config: ConditionsConfig

    def analyze(self, sweep_dir, out_dir: Path, log=print) -> list[Path]:
        from . import development, figures, tables
        from .runs import load_study, write_runs_csv
        cfg = self.config
        sources = [Path(sweep_dir)] if isinstance(sweep_dir, (str, Path)) else [Path(s) for s in sweep_dir]
        out_dir = Path(out_dir)
        study = load_study(sources, cfg.by, cfg.ignore, 0, cfg.fill)
        runs = study.runs
        groups = conditions(runs)
        morphs = sorted({r.morph for r in runs})
        if len(morphs) != 1:
            raise ConfigError(f"--analyzer conditions compares conditions of one morphology; these runs have {morphs}")
        for name in (cfg.reference, cfg.baseline):
            if name and name not in groups:
                raise ConfigError(f"analyzer.reference/baseline={name!r}: no such condition; the conditions are: "
                                  + "; ".join(groups))
        out_dir.mkdir(parents=True, exist_ok=True)
        runs_csv = out_dir / "runs.csv"
        written = []
        if not any(s.is_file() and s.resolve() == runs_csv.resolve() for s in sources):
            write_runs_csv(runs, runs_csv, study.keys, study.setup, extra=list(cfg.columns))
        written.append(runs_csv)
        finals = {name: tables.final_values(rs, cfg.fitness) for name, rs in groups.items()}
        rows = _compare(groups, cfg.fitness, cfg)
        written.append(tables.write_csv(rows, FIELDS, out_dir / "stats.csv"))
        morph = morphs[0]
        extra = {}
        for column in cfg.columns:
            _require_column(runs, column)
            extra[column] = _compare(groups, column, cfg)
            written.append(tables.write_csv(extra[column], FIELDS, out_dir / f"stats_{column}.csv"))
        fig_files = figures._save(_curves(morph, groups, cfg.fitness), out_dir, f"fitness_{morph}", cfg.formats, cfg.dpi)
        fig_files += figures._save(_finals(morph, finals), out_dir, f"final_{morph}", cfg.formats, cfg.dpi)
        developing = {name: rs for name, rs in groups.items() if development.medians(rs)}
        if developing:
            fig_files += figures._save(development.figure(morph, developing), out_dir, f"development_{morph}",
                                       cfg.formats, cfg.dpi)
        for column in cfg.columns:
            fig_files += figures._save(_curves(morph, groups, column), out_dir, f"{column}_{morph}", cfg.formats,
                                       cfg.dpi)
        written += fig_files
        dev_rows = development.table({(morph, name, 0): rs for name, rs in developing.items()},
                                     [(morph, name) for name in developing])
        robust = robustness_rows(cfg.robustness, out_dir, groups, sources)
        if robust:
            written.append(tables.write_csv(robust, ["condition", *ROBUSTNESS_FIELDS], out_dir / "robustness.csv"))
        pngs = [p.name for p in fig_files if p.suffix == ".png"] or [p.name for p in fig_files]
        report = _report(runs, groups, rows, dev_rows, pngs, cfg, morph, study.keys, extra, study.setup)
        report += robustness_lines(robust, list(groups))
        (out_dir / "report.md").write_text(report)
        written.append(out_dir / "report.md")
        for path in written:
            log(f"analyze: wrote {path}")
        return written


def _compare(groups: dict, column: str, cfg: ConditionsConfig) -> list[dict]:
    """Per condition: n, median, quartiles of ``column`` at the last generation; U, p, Holm p and
    A12 against the reference and against the baseline (Holm within each of the two families)."""
    from . import tables
    from .stats import compare, describe, holm

    finals = {name: tables.final_values(rs, column) for name, rs in groups.items()}
    rows = []
    for name, rs in groups.items():
        row = {"condition": name, **describe(finals[name]), "excluded": sum(not r.complete for r in rs)}
        for tag, other in (("ref", cfg.reference), ("base", cfg.baseline)):
            c = compare(finals[name], finals[other]) if other and name != other else None
            row.update({f"u_{tag}": c.u if c else math.nan, f"p_{tag}": c.p if c else math.nan,
                        f"a12_{tag}": c.a12 if c else math.nan})
        rows.append(row)
    for tag in ("ref", "base"):
        for row, p in zip(rows, holm([r[f"p_{tag}"] for r in rows])):
            row[f"p_{tag}_holm"] = float(p)
    return rows


def _require_column(runs, column: str) -> None:
    """A column to compare must be in every run's history: one line naming the runs without it."""
    missing = [r.run for r in runs if r.rows and column not in r.rows[-1]]
    if missing:
        raise ConfigError(f"analyzer.columns: {column!r} is not a history column of {len(missing)} run(s) "
                          f"(e.g. {missing[0]}); the history columns are: {', '.join(runs[0].rows[-1]) if runs[0].rows else 'none'}")


ROBUSTNESS_FIELDS = ["run", "perturbation", "overrides", "forward", "unperturbed", "kept", "unstable"]


def robustness_rows(path: str, out_dir: Path, groups: dict, sources: list[Path]) -> list[dict]:
    """The robustness rows with each run's condition: from ``path`` (the robustness command's
    CSV, runs named by their directories; a row that names its condition keeps it, the others
    get that of the analyzed run they name), else from ``out_dir``'s robustness.csv (written
    by an earlier analysis, conditions included); [] if there is neither."""
    import csv

    given = Path(path) if path else out_dir / "robustness.csv"
    if not given.is_file():
        if path:
            raise ConfigError(f"analyzer.robustness={path}: no such file")
        return []
    with open(given, newline="") as f:
        rows = list(csv.DictReader(f))
    if rows and all(r.get("condition") for r in rows):
        return rows
    where = {}
    for name, runs in groups.items():
        for r in runs:
            for source in sources:  # a run is named within its sweep, or within the sources' common folder
                for base in (source, *source.resolve().parents):
                    if source.is_dir() and (base / r.run / "history.csv").exists():
                        where[(base / r.run).resolve()] = (name, r.run)
    out = []
    for row in rows:
        if row.get("condition"):  # named by the robustness command (runs analyzed from a runs.csv)
            if row["condition"] not in groups:
                raise ConfigError(f"analyzer.robustness={path}: condition {row['condition']!r} is not one of the "
                                  "analyzed conditions: " + "; ".join(groups))
            out.append({**row, "run": "/".join(Path(row["run"]).parts[-2:])})
            continue
        found = where.get(Path(row["run"]).resolve())
        if found is None:
            raise ConfigError(f"analyzer.robustness={path}: run {row['run']} is not one of the analyzed runs")
        out.append({**row, "condition": found[0], "run": found[1]})
    return out


def robustness_lines(rows: list[dict], order: list[str]) -> str:
    """The report's robustness section: per perturbation, the fraction of the unperturbed
    distance each condition's best controllers keep (median and quartiles over runs)."""
    if not rows:
        return ""
    lines = ["## Robustness", "",
             "Each complete run's best controller replayed (`python -m morphdev.robustness`, its own development "
             "included) unperturbed and perturbed; *kept*: the forward distance as a fraction of the unperturbed "
             "replay's (a run whose unperturbed replay does not move forward has none). One table per perturbation.",
             ""]
    for perturbation in dict.fromkeys(r["perturbation"] for r in rows):
        mine = [r for r in rows if r["perturbation"] == perturbation]
        lines += [f"### {perturbation} (`{mine[0]['overrides']}`)", "",
                  "| condition | n | kept: median | q25 | q75 | unstable |", "|---|---|---|---|---|---|"]
        for name in order:
            kept = np.array([float(r["kept"]) for r in mine if r["condition"] == name], dtype=float)
            kept = kept[np.isfinite(kept)]
            if not kept.size:
                continue
            q25, med, q75 = np.percentile(kept, [25, 50, 75])
            unstable = sum(int(r["unstable"]) for r in mine if r["condition"] == name)
            lines.append(f"| {name} | {kept.size} | {med:.3f} | {q25:.3f} | {q75:.3f} | {unstable} |")
        lines.append("")
    return "\n".join(lines)


def _curves(morph: str, groups: dict, column: str):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (name, rs) in enumerate(groups.items()):
        done = [r for r in rs if r.complete]
        if not done:
            continue
        length = min(len(r.rows) for r in done)
        c = np.array([r.column(column)[:length] for r in done])
        q25, median, q75 = np.percentile(c, [25, 50, 75], axis=0)
        ax.plot(np.arange(length), median, lw=1.5, color=cycle[i % len(cycle)], label=f"{name} (n={len(done)})")
        ax.fill_between(np.arange(length), q25, q75, color=cycle[i % len(cycle)], alpha=0.15, lw=0)
    what = f"{column} fitness" if column in ("best", "best_ever") else column
    ax.set(title=f"{morph}: {what} per generation (median, 25-75 % band)", xlabel="generation",
           ylabel=f"{what} (m)" if column in ("best", "best_ever") else column)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return fig


def _finals(morph: str, finals: dict):
    import matplotlib.pyplot as plt

    shown = {k: v for k, v in finals.items() if len(v)}
    fig, ax = plt.subplots(figsize=(1.6 * len(shown) + 2, 4.5))
    ax.boxplot(list(shown.values()), whis=1.5, showfliers=True, flierprops={"marker": "o", "markersize": 3})
    ax.set_xticks(range(1, len(shown) + 1), [k.replace(", ", ",\n") for k in shown], fontsize=7)
    ax.set(title=f"{morph}: final best fitness per condition", ylabel="final best fitness (m)")
    ax.grid(alpha=0.3, axis="y")
    return fig


def _table_lines(rows: list[dict], cfg: ConditionsConfig) -> list[str]:
    def star(p):
        return "*" if isinstance(p, float) and p < cfg.alpha else ""

    return [f"| {r['condition']} | {r['n']} | {_num(r['median'])} | {_num(r['q25'])} | {_num(r['q75'])} | "
            f"{_num(r['p_ref'])} | {_num(r['p_ref_holm'])}{star(r['p_ref_holm'])} | {_num(r['a12_ref'])} | "
            f"{_num(r['p_base'])} | {_num(r['p_base_holm'])}{star(r['p_base_holm'])} | {_num(r['a12_base'])} |"
            for r in rows]


def _num(x) -> str:
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else (f"{x:.4g}" if isinstance(x, float) else str(x))


def _settings_args(cfg: ConditionsConfig) -> str:
    """The ``--set`` options of the comparison's settings that are not their defaults (what the
    report's line to regenerate it needs besides the CSVs), in double quotes for a shell; ''
    for none. Condition names are written as quoted strings (``baseline=''``: none)."""
    default = ConditionsConfig()
    args = []
    for key in ("reference", "baseline"):
        if getattr(cfg, key) != getattr(default, key):
            args.append(f"{key}='{getattr(cfg, key)}'")
    if cfg.fitness != default.fitness:
        args.append(f"fitness={cfg.fitness}")
    if list(cfg.columns):
        args.append(f"columns=[{','.join(cfg.columns)}]")
    for a in args:
        if any(c in a for c in ('"', "$", "`", "\\")):
            raise ConfigError(f"analyzer setting {a}: a name with quotes, $ or backslashes cannot be written "
                              "into the report's command")
    return "".join(f' --set "{a}"' for a in args)


def _report(runs, groups, rows, dev_rows, figures, cfg, morph, keys, extra=None, setup=None) -> str:
    from .development import report_lines
    from .report import seeds_line, setup_lines

    gens = sorted({r.generations_expected for r in runs})
    left_out = [r for r in runs if not r.complete]
    lines = ["# Development conditions: analysis", "",
             "Written by `python -m morphdev.analyze --analyzer conditions`. Regenerate from this folder's CSVs with",
             f"`python -m morphdev.analyze <this folder>/runs.csv --analyzer conditions{_settings_args(cfg)} "
             "--out <this folder>`.", "",
             "## Design", "", f"- morphology: {morph}", f"- conditions (by {', '.join(keys) or 'growth.until'}):"]
    for name, rs in groups.items():
        role = " (reference)" if name == cfg.reference else (" (baseline)" if name == cfg.baseline else "")
        lines.append(f"  - `{name}`{role}: {len(rs)} runs, {sum(r.complete for r in rs)} complete")
    lines += [seeds_line(runs), f"- generations: {', '.join(map(str, gens))}",
              f"- runs left out (missing or incomplete): {len(left_out)}"
              + (": " + ", ".join(r.run for r in left_out) if left_out else ""), "",
              *setup_lines(setup or {}),
              "## Final best fitness per condition", "",
              f"Fitness: the history column `{cfg.fitness}` at each complete run's last generation (m). Two-sided "
              "Mann-Whitney U (scipy) of each condition against the reference (`ref`) and against the baseline "
              "(`base`); Holm-corrected within each of the two families; A12 (Vargha-Delaney) > 0.5: the condition "
              f"is better. Significance: p < {cfg.alpha:g}.", "",
              "| condition | n | median | q25 | q75 | p vs ref | p (Holm) | A12 vs ref | p vs base | p (Holm) | A12 vs base |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += _table_lines(rows, cfg)
    for column, column_rows in (extra or {}).items():
        lines += ["", f"## Final `{column}` per condition", "",
                  f"The history column `{column}` at each complete run's last generation, compared as above "
                  f"(`stats_{column}.csv`; A12 > 0.5: the condition's value is larger).", "",
                  "| condition | n | median | q25 | q75 | p vs ref | p (Holm) | A12 vs ref | p vs base | p (Holm) | A12 vs base |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        lines += _table_lines(column_rows, cfg)
    lines += ["", "## Figures", ""]
    for fig in figures:
        if not fig.startswith("development_"):
            lines += [f"![{fig}]({fig})", ""]
    lines += report_lines(dev_rows, [f for f in figures if f.startswith("development_")])
    lines += ["## Files", "", "- `runs.csv`: every run's history rows with its condition's keys (the study's raw data)",
              "- `stats.csv`: the table above", ""]
    return "\n".join(lines)
