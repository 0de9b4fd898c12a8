"""``report.md``: the design, the runs left out, the statistics, the figures and the claims."""
from __future__ import annotations

import math

from .runs import Run
from .stats import smallest_p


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


def _verdict_cell(r: dict) -> str:
    """One setting of one variant in a cell: ``median (p 0.03*, A12 0.8)``."""
    if r["p"] != r["p"]:
        return _num(r["median"])
    star = "*" if r["significant"] is True else ""
    return f"{_num(r['median'])} (p {_num(r['p'], 3)}{star}, A12 {_num(r['a12'], 3)})"


def seeds_line(runs: list[Run]) -> str:
    """The design's seeds; when the settings were run with different seeds (a study grown by
    pieces), how many each has, so the line does not read as every setting's."""
    seeds = sorted({r.seed for r in runs})
    if not seeds:
        return "- seeds: none"
    line = f"- seeds: {len(seeds)} ({seeds[0]}..{seeds[-1]})"
    per = {}
    for r in runs:
        per.setdefault((r.morph, r.until, r.variant_label), set()).add(r.seed)
    counts = sorted({len(v) for v in per.values()})
    if len(counts) > 1:
        line += f", not run in every setting: {counts[0]} to {counts[-1]} seeds a setting (n in the tables below)"
    return line


def power_note(stats: list[dict], alpha: float) -> list[str]:
    """A design line when some test cannot reach p < alpha whatever its runs do (too few of them)."""
    refs = {(r["morph"], r["variant"]): r["n"] for r in stats if r["setting"] == "reference"}
    sizes = sorted({(r["n"], refs.get((r["morph"], r["variant"]), 0)) for r in stats if r["setting"] != "reference"})
    weak = [(a, b, smallest_p(a, b)) for a, b in sizes if smallest_p(a, b) >= alpha]
    if not weak:
        return []
    cases = ", ".join(f"n = {a} vs {b}: p >= {p:.3g}" for a, b, p in weak)
    return [f"- power: with these runs per group a two-sided Mann-Whitney U test cannot reach p < {alpha:g} "
            f"whatever the runs do ({cases}); the claims it decides read \"cannot tell\""]


def side_by_side(stats: list[dict], claims: list[dict], variants: list[str], alpha: float) -> list[str]:
    """The variants as columns: per morphology and setting median (p, A12); per claim the verdict."""
    by = {(r["morph"], r["setting"], r["variant"]): r for r in stats}
    rows = []
    for morph, setting in dict.fromkeys((r["morph"], r["setting"]) for r in stats):
        cells = [_verdict_cell(by[(morph, setting, v)]) if (morph, setting, v) in by else "" for v in variants]
        rows.append([morph, setting, *cells])
    lines = ["## Variants side by side", "",
             "Median final best fitness; for a growth setting its p against the reference of the same "
             f"variant (* p < {alpha:g}) and A12. Details in the tables below.", ""]
    lines += _table(["morph", "setting", *variants], rows) + [""]
    verdicts = {(c["claim"], c["variant"]): c["verdict"] for c in claims}
    shown = [c for c in dict.fromkeys(c["claim"] for c in claims)
             if any(verdicts.get((c, v), "no data") != "no data" for v in variants)]
    if shown:
        lines += ["The paper's claims with data in at least one variant:", ""]
        lines += _table(["claim", *variants], [[c, *(verdicts.get((c, v), "") for v in variants)] for c in shown])
        lines.append("")
    return lines


def setup_lines(setup: dict) -> list[str]:
    """The "Setup" section: every key the runs share (``variants.setup``); none without one."""
    if not setup:
        return []
    names = {"sim": "the engine", "learner": "the learner", "development": "the development",
             "growth": "the growth schedule of the growth runs", "evaluator": "how episodes were spread over cores",
             "record": "the recorder"}
    lines = ["## Setup", "",
             "What every run of the study shares besides the design's own morph, growth.until and seed: its "
             "config groups' options and the keys set on the command line (every other key is its option's "
             "default; each run's `.hydra/config.yaml` holds them all). They are runs.csv's setup columns too.",
             ""]
    lines += [f"- `{key}`: {value}" + (f" ({names[key]})" if key in names else "") for key, value in setup.items()]
    return lines + [""]


def render(*, runs: list[Run], stats: list[dict], claims: list[dict], notes: list[str],
           figures: list[str], config, morphs: list[str], keys: list[str] = (), variants: list[str] = (),
           config_notes: bool = False, setup: dict | None = None) -> str:
    """The Markdown report (no timestamps: the same CSVs give the same bytes).

    With variant keys the runs, statistics and claims tables gain a variant column and, with
    two variants or more, a "Variants side by side" table comes first; without keys, the
    report is the single-study one.
    ``config_notes``: some notes came from the runs' configs and are kept in config_notes.json.
    ``setup``: what every run shares (the engine, ...), a section of its own after the design
    (none for a runs.csv written without setup columns).
    """
    complete = [r for r in runs if r.complete]
    many = bool(keys)
    left_out = sorted((r for r in runs if not r.complete),
                      key=lambda r: [int(p) if p.isdigit() else p for p in r.run.split("/")])
    gens = sorted({r.generations_expected for r in runs})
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
        seeds_line(runs),
        f"- generations: {', '.join(map(str, gens))}",
        f"- runs: {len(runs)} in the design, {len(complete)} complete, {len(left_out)} left out of the statistics",
        *power_note(stats, config.alpha),
    ]
    if many:
        lines.append(f"- variants (by {', '.join(keys)}), each with its own reference and Holm family:")
        for v in variants:
            mine = [r for r in runs if r.variant_label == v]
            lines.append(f"  - `{v}`: {len(mine)} runs, {sum(r.complete for r in mine)} complete")
    lines.append("")
    lines += setup_lines(setup or {})
    lines += [
        "## Runs left out (missing or incomplete)",
        "",
    ]
    if left_out:
        head = ["run", "morph", "variant", "G", "seed", "status", "why"] if many else \
            ["run", "morph", "G", "seed", "status", "why"]
        lines += _table(head, [[r.run, r.morph, *([r.variant_label] if many else []), r.until, r.seed, r.status,
                                r.why()] for r in left_out])
    else:
        lines.append("None: every run of the design finished.")
    lines.append("")
    if len(variants) > 1:  # with one variant the table would only repeat the tables below it
        lines += side_by_side(stats, claims, variants, config.alpha)
    same = "morphology and variant" if many else "morphology"
    lines += [
        "## Final best fitness against the reference",
        "",
        f"Fitness: the history column `{config.fitness}` at each run's last generation (m, as the runs' `episode.fitness` scores it: `head_x` the head's final x, its 0.16 m start included; `forward` the front's displacement along +x). "
        "Only complete runs. Two-sided Mann-Whitney U (`scipy.stats.mannwhitneyu`, default method) of each "
        f"growth setting against the reference of the same {same}; `p_holm`: Holm-corrected over the "
        f"settings of that {same}; A12 (Vargha-Delaney) = U1 / (n1 n2) from scipy's U of the setting "
        f"(> 0.5: growth better). Significance: p < {config.alpha:g}. The paper reports raw p-values.",
        "",
    ]
    variant = ["variant"] if many else []
    lines += _table(["morph", *variant, "setting", "n", "excluded", "median", "q25", "q75", "U", "p", "p (Holm)",
                     "A12", "p < alpha"],
                    [[r["morph"], *([r["variant"]] if many else []), r["setting"], r["n"], r["excluded"], r["median"],
                      r["q25"], r["q75"], r["u"], r["p"], r["p_holm"], r["a12"],
                      "yes" if r["significant"] is True else ("" if r["significant"] == "" else "no")]
                     for r in stats])
    lines += ["", "## Claims of the paper on this data", "",
              "Verdicts: holds / fails / not significant / cannot tell (why: the design could not have decided "
              "it, e.g. too few runs for p < alpha or growth that ends after the last generation) / no data "
              "(see `claims.csv`; generated from the CSVs)"
              + ("; each claim within one variant." if many else "."), ""]
    lines += _table([*variant, "claim", "paper", "this data", "verdict"],
                    [[*([c["variant"]] if many else []), c["claim"], c["paper"], c["this data"],
                      f"**{c['verdict']}**"] for c in claims])
    lines += ["", "## Figures", ""]
    for fig in figures:
        lines.append(f"![{fig}]({fig})")
        lines.append("")
    lines.append("Fig. 2: median over runs of the best fitness per generation, band 25-75 %. "
                 "Fig. 3: final best fitness per setting, whiskers 1.5 IQR, outliers as points. "
                 "Fig. 4: best fitness at generation G (fully grown), absolute and as % of the run's final best. "
                 "Every figure also exists as SVG."
                 + (" One panel per variant (shared y axis); Fig. 4: one row per variant." if many else ""))
    if notes:
        lines += ["", "## Notes", ""] + [f"- {n}" for n in notes]
    columns = f"morph, {', '.join(keys)}, G, seed, status" if many else "morph, G, seed, status"
    lines += ["", "## Files", "",
              f"- `runs.csv`: every run's history rows with {columns} (the study's raw data)",
              "- `stats.csv`: the table above; `end_of_development.csv`: Fig. 4's numbers; `claims.csv`: the claims",
              *(["- `config_notes.json`: the notes drawn from the runs' configs, which runs.csv does not hold "
                 "(read back when this report is regenerated from runs.csv)"] if config_notes else []),
              ""]
    return "\n".join(lines)
