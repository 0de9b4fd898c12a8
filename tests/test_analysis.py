"""The paper's analyzer on a synthetic sweep whose numbers are known (p-values and A12 against scipy),
and on real tiny sweeps with variants (learner=multineat,neat; separate sweep directories)."""
from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import stats

from morphdev.plugins import get_registry
from morphdev.rundir import RunDir
from tests.conftest import run_cli

GENERATIONS = 8
MORPHS = {"quadruped": 4, "hexapod": 6}
UNTILS = [0, 2, 4]
SEEDS = range(6)


def final_best(morph: str, until: int, seed: int) -> float:
    """Known finals: G=2 clearly better than the reference for the quadruped, G=4 overlapping it."""
    base = {"quadruped": 1.0, "hexapod": 0.5}[morph]
    shift = {0: 0.0, 2: 0.3, 4: 0.02}.get(until, 0.0)
    return round(base + shift + 0.05 * ((seed * 7 + until) % 6), 6)


def write_job(job: Path, morph: str, until: int, seed: int, generations: int, finished: bool = True,
              config: dict | None = None, choices: dict | None = None, overrides: list | None = None,
              shift: float = 0.0) -> None:
    """A run directory as a job writes it; ``config``/``choices``/``overrides`` add to its setup,
    ``shift`` to its known final fitness."""
    (job / ".hydra").mkdir(parents=True)
    full = {"generations": GENERATIONS, "seed": seed, "morph": {"name": "legged", "legs": MORPHS[morph]},
            "growth": {"name": "none" if until == 0 else "linear", "until": until}, "sim": {"name": "mujoco"}}
    for key, value in (config or {}).items():
        node = full
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    (job / ".hydra" / "config.yaml").write_text(yaml.safe_dump(full))
    (job / ".hydra" / "hydra.yaml").write_text(yaml.safe_dump(
        {"hydra": {"runtime": {"choices": {"morph": morph, **(choices or {})}}}}))
    (job / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump([f"morph={morph}", f"growth.until={until}",
                                                                 f"seed={seed}", *(overrides or [])]))
    final = final_best(morph, until, seed) + shift
    rows = []
    for g in range(generations):
        best = final * (g + 1) / GENERATIONS  # rises to the known final
        stage = 1.0 if until == 0 else min(g / until, 1.0)
        rows.append({"generation": g, "stage": stage, "leg_length_m": 0.1 + 0.075 * stage, "best": best,
                     "best_ever": best, "median": best / 2, "mean": best / 2, "q25": best / 3, "q75": best / 1.5,
                     "evaluations": 6 * (g + 1), "unstable": 0, "wall_s": 0.01})
    run = RunDir(job)
    run.write_history(rows, list(rows[0]))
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


@pytest.mark.slow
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


@pytest.mark.slow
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


@pytest.mark.slow
def test_claims_table_is_generated(analyzed):
    out = analyzed[0]
    claims = {c["claim"]: c for c in read_csv(out / "claims.csv")}
    # no G=60 in this design
    assert claims["quadruped: growth until G = 60 beats the reference"]["verdict"] == "no data"
    # quadruped (base 1.0) beats hexapod (base 0.5) in every pair
    order = claims["absolute final fitness: quadruped > hexapod > octopod"]
    assert order["verdict"] == "holds"
    # 5-6 runs per group can reach p < 0.05, so the design decides: G=2 is significantly better
    assert claims["quadruped: other G worse or not significant"]["verdict"] == "fails"
    assert {c["verdict"] for c in claims.values()} <= {"holds", "fails", "not significant", "no data"}
    assert "- power:" not in (out / "report.md").read_text()


@pytest.mark.slow
def test_report_regenerates_from_runs_csv(analyzed, tmp_path):
    first, second = analyzed[0], tmp_path / "second"
    second.mkdir()
    (second / "runs.csv").write_bytes((first / "runs.csv").read_bytes())
    analyze(second / "runs.csv", second)
    for name in ["report.md", "stats.csv", "claims.csv", "end_of_development.csv", "runs.csv"]:
        assert (second / name).read_text() == (first / name).read_text(), name
    # the figures too, byte for byte: an SVG carries no date and no random element ids
    for name in ["fig3_quadruped.svg", "fig4.svg", "fig4.png"]:
        assert (second / name).read_bytes() == (first / name).read_bytes(), name


@pytest.mark.slow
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
    assert unknown.returncode == 2 and "unknown analyzer; known: conditions, paper" in unknown.stderr


@pytest.mark.slow
def test_core_entry_imports_no_scipy_or_matplotlib():
    code = "import sys, morphdev.analyze; assert not {'scipy', 'matplotlib'} & set(sys.modules), sorted(sys.modules)"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
    code = ("import sys, morphdev.plugins as r; r.get_registry(); "
            "assert not {'scipy', 'matplotlib'} & set(sys.modules)")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


# --- variants -----------------------------------------------------------------------------

TINY = ["morph=quadruped", "generations=3", "learner.population=6", "progress=false", "record=false"]


def real_sweep(where: Path, *overrides: str) -> Path:
    """A real tiny sweep (MuJoCo, population 6, 3 generations) into ``where``."""
    done = run_cli("-m", *TINY, *overrides, f"hydra.sweep.dir={where}", cwd=where.parent, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return where


def job_finals(sweep: Path) -> dict:
    """(learner, until) -> {seed: final best}, read straight from the jobs' own files."""
    out: dict = {}
    for job in sweep.glob("*/.hydra/overrides.yaml"):
        given = dict(o.split("=", 1) for o in yaml.safe_load(job.read_text()))
        rows = read_csv(job.parent.parent / "history.csv")
        key = (given.get("learner", "neat"), int(given["growth.until"]))
        out.setdefault(key, {})[int(given["seed"])] = float(rows[-1]["best"])
    return out


def analyze_cli(*args: str, cwd: Path):
    return run_cli(*map(str, args), cwd=cwd, module="morphdev.analyze", timeout=300)


@pytest.fixture(scope="module")
def two_learners(tmp_path_factory) -> Path:
    """One real sweep with two variants: learner=multineat,neat x G = 0, 1, 2 x 3 seeds."""
    root = tmp_path_factory.mktemp("learners")
    return real_sweep(root / "sweep", "growth.until=0,1,2", "seed=range(3)", "learner=multineat,neat")


@pytest.fixture(scope="module")
def two_sweeps(tmp_path_factory) -> tuple[Path, Path]:
    """Two real sweeps, one per learner: the second relies on the default (neat), no override."""
    root = tmp_path_factory.mktemp("separate")
    a = real_sweep(root / "a", "growth.until=0,2", "seed=range(3)", "learner=multineat")
    b = real_sweep(root / "b", "growth.until=0,2", "seed=range(3)")
    return a, b


@pytest.mark.slow
def test_each_variant_has_its_own_reference_and_holm_family(two_learners, tmp_path):
    files = analyze(two_learners, tmp_path)
    rows = {(r["variant"], int(r["until"])): r for r in read_csv(tmp_path / "stats.csv")}
    finals = job_finals(two_learners)
    refs = {v: [x for _, x in sorted(finals[(v, 0)].items())] for v in ("multineat", "neat")}
    # the check below could not tell one reference from another if they were equal
    assert sorted(refs["multineat"]) != sorted(refs["neat"])
    assert {v for v, _ in rows} == {"learner=multineat", "learner=neat"}
    for learner, ref in refs.items():
        variant = f"learner={learner}"
        assert float(rows[(variant, 0)]["median"]) == pytest.approx(np.median(ref), rel=1e-8)
        assert rows[(variant, 0)]["setting"] == "reference" and rows[(variant, 0)]["n"] == "3"
        raw = []
        for until in (1, 2):
            x = list(finals[(learner, until)].values())
            expected = stats.mannwhitneyu(x, ref, alternative="two-sided")
            row = rows[(variant, until)]
            assert float(row["p"]) == pytest.approx(expected.pvalue, rel=1e-8)
            assert float(row["a12"]) == pytest.approx(expected.statistic / 9, rel=1e-8)
            assert float(row["median"]) == pytest.approx(np.median(x), rel=1e-8)
            raw.append(expected.pvalue)
        # Holm over this variant's two tests only (over all four the factors would be 4 and 3)
        lo = min(raw)
        for until, p in zip((1, 2), raw):
            holm = min(1.0, 2 * lo) if p == lo else min(1.0, max(2 * lo, p))
            assert float(rows[(variant, until)]["p_holm"]) == pytest.approx(holm, rel=1e-8)

    runs = read_csv(tmp_path / "runs.csv")
    header = list(runs[0])
    assert header[:3] == ["morph", "learner", "until"]
    assert {(r["learner"], r["seed"]) for r in runs} == {(v, str(s)) for v in refs for s in range(3)}
    claims = read_csv(tmp_path / "claims.csv")
    assert list(claims[0])[:2] == ["variant", "claim"]
    assert {c["variant"] for c in claims} == {"learner=multineat", "learner=neat"}
    end = read_csv(tmp_path / "end_of_development.csv")
    assert list(end[0])[:2] == ["morph", "variant"] and len(end) == 2 * 2 * 3
    report = (tmp_path / "report.md").read_text()
    assert "- variants (by learner), each with its own reference and Holm family:" in report
    assert "## Variants side by side" in report
    assert "| morph | setting | learner=multineat | learner=neat |" in report
    assert "| quadruped | learner=neat | G=2 | 3 | 0 |" in report
    assert {p.name for p in files} >= {"fig2_quadruped.png", "fig3_quadruped.png", "fig4.png"}


@pytest.mark.slow
def test_a_missing_job_keeps_its_variant(two_learners, tmp_path):
    sweep = tmp_path / "sweep"
    shutil.copytree(two_learners, sweep)
    gone = next(j.parent.parent for j in sorted(sweep.glob("*/.hydra/overrides.yaml"))
                if {"learner=neat", "growth.until=2"} <= set(yaml.safe_load(j.read_text())))
    seed = next(int(o.split("=")[1]) for o in yaml.safe_load((gone / ".hydra/overrides.yaml").read_text())
                if o.startswith("seed="))
    shutil.rmtree(gone)
    analyze(sweep, tmp_path / "out")
    rows = {(r["variant"], int(r["until"])): r for r in read_csv(tmp_path / "out" / "stats.csv")}
    assert (rows[("learner=neat", 2)]["n"], rows[("learner=neat", 2)]["excluded"]) == ("2", "1")
    assert all(r["excluded"] == "0" for k, r in rows.items() if k != ("learner=neat", 2))
    report = (tmp_path / "out" / "report.md").read_text()
    assert f"| {gone.name} | quadruped | learner=neat | 2 | {seed} | missing |" in report


@pytest.mark.slow
def test_separate_sweeps_analyzed_together(two_sweeps, tmp_path):
    a, b = two_sweeps
    done = analyze_cli(a, b, "--out", tmp_path / "both", "--set", "formats=[png]", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "12 runs" in done.stdout and "variants by learner" in done.stdout
    both = read_csv(tmp_path / "both" / "stats.csv")
    for sweep, learner in ((a, "multineat"), (b, "neat")):
        alone_out = tmp_path / sweep.name
        analyze(sweep, alone_out, formats=["png"])
        alone = read_csv(alone_out / "stats.csv")
        assert "variant" not in alone[0]  # one sweep by itself: no variant keys
        mine = [{k: v for k, v in r.items() if k != "variant"} for r in both if r["variant"] == f"learner={learner}"]
        assert mine == alone, learner
    runs = read_csv(tmp_path / "both" / "runs.csv")
    names = {r["run"] for r in runs}
    assert len(names) == 12 and {n.split("/")[0] for n in names} == {"a", "b"}
    assert {r["learner"] for r in runs if r["run"].startswith("b/")} == {"neat"}
    # the combined runs.csv regenerates the same tables
    again = tmp_path / "again"
    again.mkdir()
    shutil.copy(tmp_path / "both" / "runs.csv", again / "runs.csv")
    analyze(again / "runs.csv", again, formats=["png"])
    for name in ("report.md", "stats.csv", "claims.csv", "end_of_development.csv", "runs.csv"):
        assert (again / name).read_text() == (tmp_path / "both" / name).read_text(), name
    # side by side: one panel per variant, so twice as wide as one sweep's figure
    import matplotlib.image

    wide = matplotlib.image.imread(tmp_path / "both" / "fig2_quadruped.png").shape[1]
    assert wide > 1.7 * matplotlib.image.imread(tmp_path / "a" / "fig2_quadruped.png").shape[1]


@pytest.mark.slow
def test_by_names_a_variant_key_and_bad_sources_are_one_line(two_sweeps, tmp_path):
    a, _ = two_sweeps
    done = analyze_cli(a, "--by", "learner", "--out", tmp_path / "by", "--set", "formats=[png]", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    rows = read_csv(tmp_path / "by" / "stats.csv")
    assert {r["variant"] for r in rows} == {"learner=multineat"}
    by_report = (tmp_path / "by" / "report.md").read_text()
    assert "- variants (by learner)" in by_report
    assert "Variants side by side" not in by_report  # one variant: nothing to set side by side
    twin = tmp_path / "copy"
    shutil.copytree(a, twin)
    for args, message in [((a, "--by", "nope", "--out", tmp_path / "x"), "--by nope: no run has that key"),
                          ((a, twin), "give --out"),
                          ((a, twin, "--out", tmp_path / "x"), "are both quadruped G=0 seed 0")]:
        bad = analyze_cli(*args, cwd=tmp_path)
        assert bad.returncode == 2 and message in bad.stderr, bad.stderr
        assert bad.stderr.strip().count("\n") == 0


@pytest.mark.slow
def test_growth_none_reference_serves_every_schedule(tmp_path):
    """growth=none (reference) is no variant; onset and linear growth each test against it."""
    for seed in SEEDS:
        write_job(tmp_path / "none" / str(seed), "quadruped", 0, seed, GENERATIONS, choices={"growth": "none"},
                  overrides=["growth=none"])
        write_job(tmp_path / "linear" / str(seed), "quadruped", 2, seed, GENERATIONS, choices={"growth": "linear"})
        write_job(tmp_path / "onset" / str(seed), "quadruped", 2, seed, GENERATIONS, choices={"growth": "onset"},
                  config={"growth.name": "onset", "growth.start": 1}, overrides=["growth=onset"], shift=-0.6)
    analyze([tmp_path / d for d in ("none", "linear", "onset")], tmp_path / "out")
    rows = {(r["variant"], r["setting"]): r for r in read_csv(tmp_path / "out" / "stats.csv")}
    assert set(rows) == {(f"growth={g}", s) for g in ("linear", "onset") for s in ("reference", "G=2")}
    ref = [final_best("quadruped", 0, s) for s in SEEDS]
    for growth, shift in (("linear", 0.0), ("onset", -0.6)):
        x = [final_best("quadruped", 2, s) + shift for s in SEEDS]
        expected = stats.mannwhitneyu(x, ref, alternative="two-sided")
        assert float(rows[(f"growth={growth}", "G=2")]["p"]) == pytest.approx(expected.pvalue, rel=1e-8)
        assert rows[(f"growth={growth}", "reference")]["n"] == "6"
    assert float(rows[("growth=linear", "G=2")]["a12"]) == 1.0 and float(rows[("growth=onset", "G=2")]["a12"]) == 0.0
    assert "its reference is growth=none" in (tmp_path / "out" / "report.md").read_text()


@pytest.mark.slow
def test_settings_that_change_no_result_are_no_variants_and_unswept_differences_are_noted(tmp_path):
    """evaluator.workers differs (ignored); episode.fitness differs without an override (noted)."""
    for until in UNTILS:
        for seed in SEEDS:
            fitness = "forward" if seed % 2 else "head_x"
            write_job(tmp_path / f"{until}-{seed}", "quadruped", until, seed, GENERATIONS,
                      config={"evaluator.workers": 1 + seed % 2, "episode.fitness": fitness},
                      overrides=[f"evaluator.workers={1 + seed % 2}"])
    analyze(tmp_path, tmp_path / "out")
    assert "variant" not in read_csv(tmp_path / "out" / "stats.csv")[0]
    report = (tmp_path / "out" / "report.md").read_text()
    assert "also differ in episode.fitness" in report and "evaluator" not in report.split("## Notes")[1]
    analyze(tmp_path, tmp_path / "by", by=["episode.fitness"])
    rows = read_csv(tmp_path / "by" / "stats.csv")
    assert {r["variant"] for r in rows} == {"episode.fitness=forward", "episode.fitness=head_x"}
    assert {r["n"] for r in rows} == {"3"}


@pytest.mark.slow
def test_an_old_runs_csv_without_variant_columns_loads(analyzed, tmp_path):
    from morphdev_plugins.analysis.runs import read_runs_csv

    old = tmp_path / "runs.csv"
    text = (analyzed[0] / "runs.csv").read_text()
    assert text.startswith("morph,until,seed,run,status,generations_expected,")
    old.write_text(text)
    runs = read_runs_csv(old)
    assert len(runs) == 36 and all(r.variant == {} and r.setup.fixed_keys() == [] for r in runs)


@pytest.mark.slow
def test_fill_names_the_engine_of_a_runs_csv_that_records_none(analyzed, tmp_path):
    """A one-engine runs.csv (no sim column) beside a pybullet sweep, compared by sim: --fill labels it."""
    mujoco = tmp_path / "mujoco" / "runs.csv"
    mujoco.parent.mkdir()
    shutil.copy(analyzed[0] / "runs.csv", mujoco)
    for until in (0, 2):
        for seed in SEEDS:
            write_job(tmp_path / "pybullet" / f"{until}-{seed}", "quadruped", until, seed, GENERATIONS,
                      config={"sim.name": "pybullet"}, choices={"sim": "pybullet"}, overrides=["sim=pybullet"],
                      shift=-0.2)
    out = tmp_path / "both"
    done = analyze_cli(mujoco, tmp_path / "pybullet", "--by", "sim", "--fill", "sim=mujoco", "--out", out,
                       "--set", "formats=[png]", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    rows = read_csv(out / "stats.csv")
    assert {r["variant"] for r in rows} == {"sim=mujoco", "sim=pybullet"}
    alone = read_csv(analyzed[0] / "stats.csv")
    mine = [{k: v for k, v in r.items() if k != "variant"} for r in rows if r["variant"] == "sim=mujoco"]
    assert mine == alone  # the filled runs are the runs.csv's study, unchanged
    quad = {r["setting"]: r for r in rows if r["variant"] == "sim=pybullet"}
    assert quad["reference"]["n"] == "6" and float(quad["G=2"]["a12"]) == 1.0
    written = read_csv(out / "runs.csv")
    assert {r["sim"] for r in written if r["run"].startswith("mujoco/")} == {"mujoco"}
    assert {r["sim"] for r in written if r["run"].startswith("pybullet/")} == {"pybullet"}
    assert "36 of the 48 runs record no sim: sim=mujoco was given them (--fill)" in (out / "report.md").read_text()
    # without --fill the runs.csv's runs are "sim=-", a variant without a name, not another engine
    unfilled = analyze([mujoco, tmp_path / "pybullet"], tmp_path / "unfilled", by=["sim"], formats=["png"])
    assert unfilled and {r["variant"] for r in read_csv(tmp_path / "unfilled" / "stats.csv")} == {"sim=-", "sim=pybullet"}
    for args, message in [(("--fill", "sim"), "--fill sim: give KEY=VALUE"),
                          (("--fill", "seed=3"), "fill: seed=3 is not a variant key")]:
        bad = analyze_cli(mujoco, tmp_path / "pybullet", *args, "--out", tmp_path / "x", cwd=tmp_path)
        assert bad.returncode == 2 and message in bad.stderr, bad.stderr


@pytest.mark.slow
def test_runs_a_sweep_left_are_finished_by_another_and_count_once(sweep, analyzed, tmp_path):
    """The fixture sweep's missing job 5 and incomplete job 9, run again in a second sweep."""
    rest = tmp_path / "rest"
    write_job(rest / "0", "quadruped", 0, 5, GENERATIONS)
    write_job(rest / "1", "quadruped", 2, 3, GENERATIONS)
    out = tmp_path / "both"
    analyze([sweep, rest], out, formats=["png"])
    rows = read_csv(out / "stats.csv")
    assert {(r["n"], r["excluded"]) for r in rows} == {("6", "0")}
    report = (out / "report.md").read_text()
    assert "None: every run of the design finished." in report
    assert "2 runs not finished in their sweep are complete in another source" in report
    runs = read_csv(out / "runs.csv")
    assert len({r["run"] for r in runs}) == 36 and {r["status"] for r in runs} == {"complete"}
    # the same runs alone still list what the first sweep left out
    assert "| 5 | quadruped | 0 | 5 | missing |" in (analyzed[0] / "report.md").read_text()
    again = tmp_path / "again"
    again.mkdir()
    shutil.copy(out / "runs.csv", again / "runs.csv")
    shutil.copy(out / "config_notes.json", again / "config_notes.json")
    analyze(again / "runs.csv", again, formats=["png"])
    assert (again / "report.md").read_text() == report


def test_a_runs_csv_beside_the_sweep_that_finishes_its_design_pools_on_the_keys_it_does_not_record(tmp_path):
    """A committed runs.csv keeps only the keys that told its runs apart; the sweep run later
    for its missing seeds records every choice. The choices the runs.csv does not keep split
    nothing (the design is one), a note says so, and a key both record still splits."""
    first, rest = tmp_path / "first", tmp_path / "rest"
    for num, (until, seed) in enumerate([(0, 0), (0, 1), (0, 2), (2, 0)]):
        write_job(first / str(num), "quadruped", until, seed, GENERATIONS, choices={"learner": "multineat"})
    analyze(first, first / "analysis", formats=["png"])
    assert read_csv(first / "analysis" / "runs.csv")[0]["learner"] == "multineat"  # a setup column
    without_setup(first / "analysis" / "runs.csv")  # as a runs.csv written before the setup columns
    assert "learner" not in read_csv(first / "analysis" / "runs.csv")[0]
    for num, seed in enumerate([1, 2]):
        write_job(rest / str(num), "quadruped", 2, seed, GENERATIONS, choices={"learner": "multineat"})
    out = tmp_path / "both"
    analyze([first / "analysis" / "runs.csv", rest], out, formats=["png"])
    rows = read_csv(out / "stats.csv")
    assert [(r["setting"], r["n"]) for r in rows] == [("reference", "3"), ("G=2", "3")]
    assert "variant" not in rows[0]
    notes = (out / "report.md").read_text()
    assert "4 of the 6 runs come from a runs.csv that does not record learner (one value for all its runs): " \
        "they are pooled with the runs that do (learner=multineat)" in notes
    # where the runs that record the key differ, it splits them, and the runs.csv's runs have no value
    neat = tmp_path / "neat"
    for num, until in enumerate([0, 2]):
        write_job(neat / str(num), "quadruped", until, 0, GENERATIONS, choices={"learner": "neat"})
    analyze([first / "analysis" / "runs.csv", rest, neat], tmp_path / "three", formats=["png"])
    cells = {(r["variant"], r["setting"]): r["n"] for r in read_csv(tmp_path / "three" / "stats.csv")}
    assert cells == {("learner=-", "reference"): "3", ("learner=-", "G=2"): "1",
                     ("learner=multineat", "G=2"): "2",
                     ("learner=neat", "reference"): "1", ("learner=neat", "G=2"): "1"}


def without_setup(path: Path) -> None:
    """Drop a runs.csv's setup columns (those between generations_expected and generation)."""
    rows = read_csv(path)
    names = list(rows[0])
    keep = names[:names.index("generations_expected") + 1] + names[names.index("generation"):]
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=keep, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def test_the_report_and_runs_csv_name_what_every_run_shares(tmp_path):
    """The engine and every other option or overridden key the runs share: a "Setup" section
    and runs.csv's setup columns, read back from runs.csv (and a key a second source differs
    in splits the study there, as any variant key)."""
    first = tmp_path / "first"
    for num, (until, seed) in enumerate([(0, 0), (0, 1), (2, 0), (2, 1)]):
        write_job(first / str(num), "quadruped", until, seed, GENERATIONS,
                  choices={"sim": "pybullet", "learner": "neat", "growth": "none" if until == 0 else "linear"},
                  config={"learner.population": 12, "progress": False},
                  overrides=["learner.population=12", "progress=false"])
    analyze(first, first / "analysis", formats=["png"])
    head = list(read_csv(first / "analysis" / "runs.csv")[0])
    assert head[:9] == ["morph", "until", "seed", "run", "status", "generations_expected", "sim", "learner", "growth"]
    assert head[9:11] == ["learner.population", "generation"]  # progress shows a run, it changes none
    report = (first / "analysis" / "report.md").read_text()
    setup = report.split("## Setup\n", 1)[1].split("\n## ", 1)[0]
    assert [line for line in setup.splitlines() if line.startswith("- ")] == [
        "- `sim`: pybullet (the engine)", "- `learner`: neat (the learner)",
        "- `growth`: linear (the growth schedule of the growth runs)", "- `learner.population`: 12"]
    again = tmp_path / "again"
    analyze(first / "analysis" / "runs.csv", again, formats=["png"])
    assert (again / "report.md").read_text() == report
    # beside a sweep on another engine the setup column is a variant key, no note needed
    other = tmp_path / "other"
    for num, until in enumerate([0, 2]):
        write_job(other / str(num), "quadruped", until, 0, GENERATIONS,
                  choices={"sim": "dart", "learner": "neat", "growth": "none" if until == 0 else "linear"},
                  config={"learner.population": 12}, overrides=["learner.population=12"])
    both = tmp_path / "both"
    analyze([first / "analysis" / "runs.csv", other], both, formats=["png"])
    cells = {(r["variant"], r["setting"]): r["n"] for r in read_csv(both / "stats.csv")}
    assert cells == {("sim=pybullet", "reference"): "2", ("sim=pybullet", "G=2"): "2",
                     ("sim=dart", "reference"): "1", ("sim=dart", "G=2"): "1"}
    assert "- `learner`: neat (the learner)" in (both / "report.md").read_text()
    assert "does not record" not in (both / "report.md").read_text()


def test_the_spread_claim_counts_the_growth_settings_it_needs(tmp_path):
    from morphdev_plugins.analysis.claims import Claims

    stats = [{"morph": "quadruped", "until": u, "n": 5, "median": 1.0, "p": 0.5, "a12": 0.5} for u in (0, 20, 60)]
    end = [{"morph": "quadruped", "until": 20, "best_at_end": v, "relative_pct": 90.0} for v in (1, 2, 3)]
    row = Claims(stats, {}, end, 0, 0.05, 10.0, {("quadruped", 60): 50})._spread_grows()
    assert row["this data"] == ("quadruped: 1 growth setting (G = 20) ending within the runs, G = 60 after the last "
                                "generation; the trend needs 2 for one morphology (the reference G = 0 has no end "
                                "of development)")
    assert row["verdict"] == "cannot tell: fewer than 2 growth settings to rank"
    only_reference = Claims(stats[:1], {}, [], 0, 0.05, 10.0)._spread_grows()
    assert (only_reference["this data"], only_reference["verdict"]) == (
        "no growth setting, only the reference G = 0", "no data")


def test_the_design_says_when_settings_were_run_with_different_seeds(analyzed, tmp_path):
    """A study grown by pieces (more seeds for some settings) says so on its seeds line; a full
    design (a missing job still belongs to it) keeps the plain line."""
    full = (analyzed[0] / "report.md").read_text()
    assert "- seeds: 6 (0..5)\n" in full
    for num, (until, seed) in enumerate([(0, 0), (0, 1), (0, 2), (0, 3), (2, 0), (2, 1)]):
        write_job(tmp_path / "runs" / str(num), "quadruped", until, seed, GENERATIONS)
    analyze(tmp_path / "runs", tmp_path / "out", formats=["png"])
    report = (tmp_path / "out" / "report.md").read_text()
    assert "- seeds: 4 (0..3), not run in every setting: 2 to 4 seeds a setting (n in the tables below)" in report
    assert {r["setting"]: r["n"] for r in read_csv(tmp_path / "out" / "stats.csv")} == {"reference": "4", "G=2": "2"}


# --- what the design can decide, and the figures' marks ------------------------------------


@pytest.mark.parametrize("n1, n2", [(1, 1), (2, 2), (3, 3), (2, 5), (4, 4), (8, 8)])
def test_smallest_p_is_two_over_the_number_of_orderings(n1, n2):
    """Without ties scipy's test is exact here: the most extreme ordering has probability 1 / C(n1 + n2, n1)
    on either side."""
    from math import comb

    from morphdev_plugins.analysis.stats import smallest_p

    assert smallest_p(n1, n2) == pytest.approx(min(1.0, 2 / comb(n1 + n2, n1)), rel=1e-9)


@pytest.mark.slow
def test_two_seeds_three_generations_cannot_tell(tmp_path):
    """The newcomer's design through the CLI: no claim of it reads holds or not significant."""
    sweep = real_sweep(tmp_path / "sweep", "growth.until=0,1,60", "seed=range(2)")
    done = analyze_cli(sweep, "--out", tmp_path / "out", "--set", "formats=[png]", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    claims = {c["claim"]: c["verdict"] for c in read_csv(tmp_path / "out" / "claims.csv")}
    n = "the design cannot reach p < 0.05 (n = 2 per group)"
    assert claims["quadruped: growth until G = 60 beats the reference"] == \
        f"cannot tell: growth until G = 60 does not end within the 3 generations; {n}"
    assert claims["quadruped: other G worse or not significant"] == f"cannot tell: {n}"
    assert claims["quadruped: growth until G = 80 beats the reference"] == "no data"
    report = (tmp_path / "out" / "report.md").read_text()
    assert "- power: with these runs per group a two-sided Mann-Whitney U test cannot reach p < 0.05" in report
    assert "n = 2 vs 2: p >= 0.333" in report
    assert f"| quadruped: other G worse or not significant | p > 0.05 | G=1: p = " in report


@pytest.mark.slow
def test_three_seeds_per_variant_cannot_tell(two_learners, tmp_path):
    analyze(two_learners, tmp_path, formats=["png"])
    claims = {(c["variant"], c["claim"]): c["verdict"] for c in read_csv(tmp_path / "claims.csv")}
    for variant in ("learner=multineat", "learner=neat"):
        assert claims[(variant, "quadruped: other G worse or not significant")] == \
            "cannot tell: the design cannot reach p < 0.05 (n = 3 per group)"


@pytest.mark.slow
def test_growth_past_the_last_generation_cannot_tell_with_enough_seeds(tmp_path):
    for until in (0, 2, 60):
        for seed in SEEDS:
            write_job(tmp_path / f"{until}-{seed}", "quadruped", until, seed, GENERATIONS)
    analyze(tmp_path, tmp_path / "out", formats=["png"])
    claims = {c["claim"]: c for c in read_csv(tmp_path / "out" / "claims.csv")}
    beats = claims["quadruped: growth until G = 60 beats the reference"]
    assert beats["verdict"] == f"cannot tell: growth until G = 60 does not end within the {GENERATIONS} generations"
    assert beats["this data"].startswith("p = ")  # the test is still reported
    # G=2 ends in time and is significantly better: the other-G claim is decided
    assert claims["quadruped: other G worse or not significant"]["verdict"] == "fails"
    assert "- power:" not in (tmp_path / "out" / "report.md").read_text()


def _short_study(tmp_path: Path, untils=(0, 2, 4), generations: int = 3):
    from morphdev_plugins.analysis import tables
    from morphdev_plugins.analysis.runs import find_runs

    for until in untils:
        for seed in range(3):
            write_job(tmp_path / f"{until}-{seed}", "quadruped", until, seed, generations,
                      config={"generations": generations})
    cells = tables.by_cell(find_runs(tmp_path), 0)
    return {"": tables.family(cells, "quadruped", "")}


def test_fig2_has_whole_generation_ticks_and_marks_where_growth_ends(tmp_path):
    from matplotlib.colors import to_rgba

    from morphdev_plugins.analysis.figures import fig2_figure

    fig = fig2_figure("quadruped", _short_study(tmp_path), "best", 0)
    ax = fig.axes[0]
    fig.canvas.draw()
    lo, hi = ax.get_xlim()
    ticks = [t for t in ax.get_xticks() if lo <= t <= hi]
    assert len(ticks) >= 2 and all(float(t).is_integer() for t in ticks), ticks
    curves = {line.get_label(): line for line in ax.get_lines() if not line.get_label().startswith("_")}
    marks = [line for line in ax.get_lines() if line.get_linestyle() == "--" and line.get_label().startswith("_")]
    # G=2 ends at generation 2 (the last of 3): one marker there, in G=2's colour; G=4 never ends
    assert [list(m.get_xdata()) for m in marks] == [[2, 2]]
    assert to_rgba(marks[0].get_color()) == to_rgba(curves["G=2 (n=3)"].get_color())
    assert "G=4 (n=3, grows past gen 2)" in curves
    assert "growth ends (G)" in [t.get_text() for t in ax.get_legend().get_texts()]


def test_fig4_legend_covers_no_box():
    from morphdev_plugins.analysis.figures import fig4_figure

    rng = np.random.default_rng(0)
    # boxes reaching the top and bottom of every panel: no corner inside the axes is free
    end = {(m, "", u): (rng.uniform(0.0, 1.0, 12), rng.uniform(0.0, 100.0, 12))
           for m in ("quadruped", "hexapod", "octopod") for u in (20, 60, 100)}
    fig = fig4_figure(end, [""])
    fig.canvas.draw()
    legend = fig.legends[0].get_window_extent()
    boxes = [p.get_window_extent() for ax in fig.axes for p in ax.patches]
    assert len(boxes) == 2 * 9
    assert not any(legend.overlaps(b) for b in boxes)
    assert not any(legend.overlaps(ax.get_window_extent()) for ax in fig.axes)
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["quadruped", "hexapod", "octopod"]


@pytest.mark.slow
def test_a_garbage_line_in_a_history_is_one_line_naming_the_file(tmp_path):
    sweep = tmp_path / "sweep"
    for i, until in enumerate((0, 60)):
        write_job(sweep / str(i), "quadruped", until, 0, GENERATIONS)
    history = sweep / "1" / "history.csv"
    with open(history, "a") as fh:
        fh.write("\x00\x00garbage,,,\n")
    before = history.read_bytes()
    out = subprocess.run([sys.executable, "-m", "morphdev.analyze", str(sweep), "--out", str(tmp_path / "a")],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0
    assert str(history) in out.stderr and f"line {GENERATIONS + 2}" in out.stderr
    assert history.read_bytes() == before and not (tmp_path / "a" / "report.md").exists()


def test_a_setting_without_complete_runs_yet_says_so():
    """A design still running: its hexapod reference is done, G = 20 and 100 are not."""
    from morphdev_plugins.analysis.claims import Claims

    nan = float("nan")
    stats = [{"morph": "hexapod", "until": 0, "n": 8, "median": 1.39, "p": nan, "p_holm": nan, "a12": nan},
             *({"morph": "hexapod", "until": u, "n": 0, "median": nan, "p": nan, "p_holm": nan, "a12": nan}
               for u in (20, 100))]
    claims = {r["claim"]: r for r in Claims(stats, {}, [], 0, 0.05, 10.0).rows()}
    assert claims["hexapod: growth until G = 20 beats the reference"]["this data"] == "no complete run of this G yet"
    assert claims["hexapod: highest median at G = 100"]["this data"] == "no complete run of this G yet"
    assert claims["hexapod: G = 100 not significant"]["this data"] == "G=100: no complete run yet"
    assert claims["octopod: the best is G = 100"]["this data"] == "not in this design"
    assert {claims[c]["verdict"] for c in claims if c.startswith(("hexapod", "octopod"))} == {"no data"}
