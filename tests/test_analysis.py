"""The paper's analyzer on a synthetic sweep whose numbers are known: p-values and A12 against scipy."""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import stats

from morphdev.registry import get_registry
from morphdev.rundir import RunDir

GENERATIONS = 8
MORPHS = {"quadruped": 4, "hexapod": 6}
UNTILS = [0, 2, 4]
SEEDS = range(6)


def final_best(morph: str, until: int, seed: int) -> float:
    """Known finals: G=2 clearly better than the reference for the quadruped, G=4 overlapping it."""
    base = {"quadruped": 1.0, "hexapod": 0.5}[morph]
    shift = {0: 0.0, 2: 0.3, 4: 0.02}[until]
    return round(base + shift + 0.05 * ((seed * 7 + until) % 6), 6)


def write_job(job: Path, morph: str, until: int, seed: int, generations: int, finished: bool = True) -> None:
    (job / ".hydra").mkdir(parents=True)
    config = {"generations": GENERATIONS, "seed": seed, "morph": {"name": "legged", "legs": MORPHS[morph]},
              "growth": {"name": "none" if until == 0 else "linear", "until": until}, "sim": {"name": "mujoco"}}
    (job / ".hydra" / "config.yaml").write_text(yaml.safe_dump(config))
    (job / ".hydra" / "hydra.yaml").write_text(yaml.safe_dump({"hydra": {"runtime": {"choices": {"morph": morph}}}}))
    (job / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump([f"morph={morph}", f"growth.until={until}",
                                                                 f"seed={seed}"]))
    final = final_best(morph, until, seed)
    rows = []
    for g in range(generations):
        best = final * (g + 1) / GENERATIONS  # rises to the known final
        stage = 1.0 if until == 0 else min(g / until, 1.0)
        rows.append({"generation": g, "stage": stage, "leg_length_m": 0.1 + 0.075 * stage, "best": best,
                     "best_ever": best, "median": best / 2, "mean": best / 2, "q25": best / 3, "q75": best / 1.5,
                     "evaluations": 6 * (g + 1), "unstable": 0, "wall_s": 0.01})
    run = RunDir(job)
    run.write_history(rows)
    if finished:
        run.write_summary({"final_best": rows[-1]["best"], "generations": generations})


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    """multirun.yaml plus job dirs 0..N in BasicSweeper's order; job 5 missing, job 9 incomplete."""
    root = tmp_path_factory.mktemp("sweep") / "multirun" / "2025-01-01" / "12-00-00"
    root.mkdir(parents=True)
    multirun = {"generations": GENERATIONS, "seed": 0, "growth": {"name": "linear", "until": 60},
                "hydra": {"sweep": {"dir": str(root), "subdir": "${hydra.job.num}"},
                          "sweeper": {"params": {"morph": "quadruped,hexapod", "growth.until": "0,2,4"}},
                          "overrides": {"task": ["seed=range(6)"]}, "runtime": {"choices": {"morph": "quadruped"}}}}
    (root / "multirun.yaml").write_text(yaml.safe_dump(multirun))
    num = 0
    for morph in MORPHS:
        for until in UNTILS:
            for seed in SEEDS:
                if num == 5:
                    pass  # never started: no directory at all
                elif num == 9:
                    write_job(root / str(num), morph, until, seed, generations=3, finished=False)
                else:
                    write_job(root / str(num), morph, until, seed, GENERATIONS)
                num += 1
    return root


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def analyzed(sweep, tmp_path_factory) -> tuple[Path, list[Path]]:
    """The analyzer's output folder and the files it reported, computed once for this module."""
    out = tmp_path_factory.mktemp("analysis")
    return out, analyze(sweep, out)


def analyze(source: Path, out: Path, **settings):
    analyzer = get_registry().build("analyzer", "paper", settings, prefix="analyzer")
    return analyzer.analyze(source, out, log=lambda *a: None)


def test_stats_match_scipy_and_left_out_runs_are_listed(analyzed):
    out = analyzed[0]
    rows = {(r["morph"], int(r["until"])): r for r in read_csv(out / "stats.csv")}
    # job 5 = quadruped G=0 seed 5 (missing); job 9 = quadruped G=2 seed 3 (incomplete)
    excluded = {("quadruped", 0, 5), ("quadruped", 2, 3)}

    def finals(morph, until):
        return [final_best(morph, until, s) * 1.0 for s in SEEDS if (morph, until, s) not in excluded]

    for morph in MORPHS:
        ref = finals(morph, 0)
        raw = []
        for until in (2, 4):
            x = finals(morph, until)
            expected = stats.mannwhitneyu(x, ref, alternative="two-sided")
            row = rows[(morph, until)]
            assert int(row["n"]) == len(x)
            assert float(row["p"]) == pytest.approx(expected.pvalue, rel=1e-8)
            assert float(row["a12"]) == pytest.approx(expected.statistic / (len(x) * len(ref)), rel=1e-8)
            assert float(row["median"]) == pytest.approx(np.median(x), rel=1e-8)
            raw.append(expected.pvalue)
        # Holm for two tests: the smaller p doubled, the larger max(that, itself)
        lo, hi = sorted(raw)
        holm = {lo: min(1, 2 * lo), hi: min(1, max(2 * lo, hi))}
        for until, p in zip((2, 4), raw):
            assert float(rows[(morph, until)]["p_holm"]) == pytest.approx(holm[p], rel=1e-8)
    assert rows[("quadruped", 0)]["excluded"] == "1" and rows[("quadruped", 2)]["excluded"] == "1"
    # G=2 is better in every pair: A12 = 1, significant
    assert float(rows[("quadruped", 2)]["a12"]) == 1.0 and rows[("quadruped", 2)]["significant"] == "True"

    report = (out / "report.md").read_text()
    assert "| 5 | quadruped | 0 | 5 | missing |" in report
    assert "| 9 | quadruped | 2 | 3 | incomplete | 3 of 8 generations" in report
    assert "## Claims of the paper on this data" in report
    runs = read_csv(out / "runs.csv")
    assert {r["status"] for r in runs if r["run"] in ("5", "9")} == {"missing", "incomplete"}


def test_figures_are_valid_png_and_svg(analyzed):
    out, files = analyzed
    names = {p.name for p in files}
    for stem in ["fig2_quadruped", "fig2_hexapod", "fig3_quadruped", "fig3_hexapod", "fig4"]:
        assert f"{stem}.png" in names and f"{stem}.svg" in names
        assert (out / f"{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        svg = (out / f"{stem}.svg").read_text()
        assert "<svg" in svg and svg.rstrip().endswith("</svg>")
    import matplotlib.image

    assert matplotlib.image.imread(out / "fig3_quadruped.png").ndim == 3


def test_claims_table_is_generated(analyzed):
    out = analyzed[0]
    claims = {c["claim"]: c for c in read_csv(out / "claims.csv")}
    # no G=60 in this design
    assert claims["quadruped: growth until G = 60 beats the reference"]["verdict"] == "no data"
    # quadruped (base 1.0) beats hexapod (base 0.5) in every pair
    order = claims["absolute final fitness: quadruped > hexapod > octopod"]
    assert order["verdict"] == "holds"
    assert {c["verdict"] for c in claims.values()} <= {"holds", "fails", "not significant", "no data"}


def test_report_regenerates_from_runs_csv(analyzed, tmp_path):
    first, second = analyzed[0], tmp_path / "second"
    second.mkdir()
    (second / "runs.csv").write_bytes((first / "runs.csv").read_bytes())
    analyze(second / "runs.csv", second)
    for name in ["report.md", "stats.csv", "claims.csv", "end_of_development.csv", "runs.csv"]:
        assert (second / name).read_text() == (first / name).read_text(), name


def test_cli_progress_and_one_line_error(sweep, tmp_path):
    ok = subprocess.run([sys.executable, "-m", "morphdev.analyze", str(sweep), "--out", str(tmp_path / "cli"),
                         "--set", "formats=[png]"],
                        capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert "36 runs" in ok.stdout and "wrote" in ok.stdout
    assert (tmp_path / "cli" / "report.md").exists() and not (tmp_path / "cli" / "fig4.svg").exists()
    empty = tmp_path / "empty"
    empty.mkdir()
    bad = subprocess.run([sys.executable, "-m", "morphdev.analyze", str(empty)], capture_output=True, text=True,
                         timeout=60)
    assert bad.returncode == 2
    assert bad.stderr.strip().count("\n") == 0 and "holds no morphdev runs" in bad.stderr
    unknown = subprocess.run([sys.executable, "-m", "morphdev.analyze", str(sweep), "--analyzer", "nope"],
                             capture_output=True, text=True, timeout=60)
    assert unknown.returncode == 2 and "unknown analyzer; known: paper" in unknown.stderr


def test_core_entry_imports_no_scipy_or_matplotlib():
    code = "import sys, morphdev.analyze; assert not {'scipy', 'matplotlib'} & set(sys.modules), sorted(sys.modules)"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
    code = ("import sys, morphdev.registry as r; r.get_registry(); "
            "assert not {'scipy', 'matplotlib'} & set(sys.modules)")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
