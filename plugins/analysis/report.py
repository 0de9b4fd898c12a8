"""``report.md``: the design, the runs left out, the statistics, the figures and the claims."""
from __future__ import annotations

import math

from .runs import Run


def _num(x, digits: int = 4) -> str:
    if x == "" or x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    return str(x)


def _table(header: list[str], rows: list[list]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_num(c) for c in row) + " |" for row in rows]
    return lines


def render(*, runs: list[Run], stats: list[dict], claims: list[dict], notes: list[str],
           figures: list[str], config, morphs: list[str]) -> str:
    """The Markdown report (no timestamps: the same CSVs give the same bytes)."""
    complete = [r for r in runs if r.complete]
    left_out = sorted((r for r in runs if not r.complete),
                      key=lambda r: [int(p) if p.isdigit() else p for p in r.run.split("/")])
    gens = sorted({r.generations_expected for r in runs})
    seeds = sorted({r.seed for r in runs})
    lines = [
        "# Morphological development study: analysis",
        "",
        "Written by `python -m morphdev.analyze` (analyzer `paper`). Regenerate from this folder's CSVs with",
        "`python -m morphdev.analyze <this folder>/runs.csv --out <this folder>`.",
        "",
        "## Design",
        "",
        f"- morphologies: {', '.join(morphs)}",
        f"- growth settings (growth.until; {config.reference_until} = reference): "
        f"{', '.join(str(u) for u in sorted({r.until for r in runs}))}",
        f"- seeds: {len(seeds)} ({seeds[0]}..{seeds[-1]})" if seeds else "- seeds: none",
        f"- generations: {', '.join(map(str, gens))}",
        f"- runs: {len(runs)} in the design, {len(complete)} complete, {len(left_out)} left out of the statistics",
        "",
        "## Runs left out (missing or incomplete)",
        "",
    ]
    if left_out:
        lines += _table(["run", "morph", "G", "seed", "status", "why"],
                        [[r.run, r.morph, r.until, r.seed, r.status, r.why()] for r in left_out])
    else:
        lines.append("None: every run of the design finished.")
    lines += [
        "",
        "## Final best fitness against the reference",
        "",
        f"Fitness: the history column `{config.fitness}` at each run's last generation (metres along +x). "
        "Only complete runs. Two-sided Mann-Whitney U (`scipy.stats.mannwhitneyu`, default method) of each "
        "growth setting against the reference of the same morphology; `p_holm`: Holm-corrected over the "
        "settings of that morphology; A12 (Vargha-Delaney) = U1 / (n1 n2) from scipy's U of the setting "
        f"(> 0.5: growth better). Significance: p < {config.alpha:g}. The paper reports raw p-values.",
        "",
    ]
    lines += _table(["morph", "setting", "n", "excluded", "median", "q25", "q75", "U", "p", "p (Holm)", "A12", "p < alpha"],
                    [[r["morph"], r["setting"], r["n"], r["excluded"], r["median"], r["q25"], r["q75"], r["u"],
                      r["p"], r["p_holm"], r["a12"], "yes" if r["significant"] is True else ("" if r["significant"] == "" else "no")]
                     for r in stats])
    lines += ["", "## Claims of the paper on this data", "",
              "Verdicts: holds / fails / not significant / no data (see `claims.csv`; generated from the CSVs).", ""]
    lines += _table(["claim", "paper", "this data", "verdict"],
                    [[c["claim"], c["paper"], c["this data"], f"**{c['verdict']}**"] for c in claims])
    lines += ["", "## Figures", ""]
    for fig in figures:
        lines.append(f"![{fig}]({fig})")
        lines.append("")
    lines.append("Fig. 2: median over runs of the best fitness per generation, band 25-75 %. "
                 "Fig. 3: final best fitness per setting, whiskers 1.5 IQR, outliers as points. "
                 "Fig. 4: best fitness at generation G (fully grown), absolute and as % of the run's final best. "
                 "Every figure also exists as SVG.")
    if notes:
        lines += ["", "## Notes", ""] + [f"- {n}" for n in notes]
    lines += ["", "## Files", "",
              "- `runs.csv`: every run's history rows with morph, G, seed, status (the study's raw data)",
              "- `stats.csv`: the table above; `end_of_development.csv`: Fig. 4's numbers; `claims.csv`: the claims",
              ""]
    return "\n".join(lines)
