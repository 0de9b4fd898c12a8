"""The committed quality-diversity study (docs/results/qd_quadruped) reproduces: the first
generations of a run without growth and of a growing one, every history column but the wall
time, and its rescored numbers are those of its runs.

Within 1e-6 (relative), not bit for bit, as for the paper's committed runs: MuJoCo's
floating-point sums differ in their last bits between processors.
"""
import csv
from pathlib import Path

import pytest

from morphdev.experiment import plan, run_experiment
from morphdev.replay import compose_config

pytestmark = pytest.mark.slow  # runs real generations of MAP-Elites

STUDY = Path(__file__).resolve().parents[1] / "docs" / "results" / "qd_quadruped"
GENERATIONS = 3
COLUMNS = ["generation", "stage", "leg_length_m", "best", "best_ever", "median", "mean", "q25", "q75", "evaluations",
           "unstable", "qd_score", "coverage"]


def committed_rows(until: int, seed: int) -> list[dict]:
    with (STUDY / "runs.csv").open() as f:
        rows = [r for r in csv.DictReader(f) if r["until"] == str(until) and r["seed"] == str(seed)]
    rows.sort(key=lambda r: int(r["generation"]))
    return rows


@pytest.mark.parametrize("until,seed", [(0, 1), (60, 0)])
def test_the_study_reproduces(until, seed, tmp_path):
    # Made before the preset had the authors' preroll and MuJoCo the scenes' moments
    overrides = ["+experiment=paper", "episode.preroll_steps=0", "sim.inertia=auto", "learner=mapelites",
                 "morph=quadruped", f"growth.until={until}", f"seed={seed}", f"generations={GENERATIONS}",
                 "record=false", "progress=false", "hydra.mode=RUN"]
    run_experiment(plan(compose_config(overrides)), tmp_path)
    with (tmp_path / "history.csv").open() as f:
        ours = list(csv.DictReader(f))
    theirs = committed_rows(until, seed)
    assert len(theirs) == 300 and len(ours) == GENERATIONS
    for a, b in zip(ours, theirs):
        for c in COLUMNS:
            assert float(a[c]) == pytest.approx(float(b[c]), rel=1e-6, abs=1e-9), (a["generation"], c)


def test_the_rescored_numbers_are_the_runs():
    """Each run's 'before' numbers in rescored.csv are its archive's at the last generation."""
    with (STUDY / "rescored.csv").open() as f:
        rescored = {r["run"]: r for r in csv.DictReader(f)}
    assert len(rescored) == 20
    with (STUDY / "runs.csv").open() as f:
        last = {}
        for r in csv.DictReader(f):
            if r["generation"] == "299":
                last[(r["until"], r["seed"])] = r
    assert len(last) == 20
    for name, row in rescored.items():
        sweep, seed = name.split("/")
        final = last[(str(row["growth.until"]), seed)]
        assert sweep == f"qd_quadruped_g{row['growth.until']}"
        assert float(row["qd_score_before"]) == pytest.approx(float(final["qd_score"]), rel=1e-9)
        assert float(row["coverage_before"]) == pytest.approx(float(final["coverage"]), rel=1e-12)
        assert float(row["best_before"]) == pytest.approx(float(final["best_ever"]), rel=1e-12)
        if row["growth.until"] == "0":  # every elite was scored on the final body already
            assert float(row["objective_changed"]) == float(row["moved_cell"]) == float(row["scored_elsewhere"]) == 0
            assert float(row["qd_score_after"]) == pytest.approx(float(row["qd_score_before"]), rel=1e-12)


def test_the_docs_table_is_the_committed_numbers():
    """docs/quality-diversity.md's table: the medians, p and A12 of rescored_compared.csv."""
    doc = (STUDY.parents[1] / "quality-diversity.md").read_text()
    with (STUDY / "rescored_compared.csv").open() as f:
        compared = {r["value"]: r for r in csv.DictReader(f)}
    rows = {"QD score of the archive as stored": ("qd_score_before", "{:.1f}"),
            "coverage of the archive as stored": ("coverage_before", "{:.3f}"),
            "QD score, every elite scored again on the grown body": ("qd_score_after", "{:.1f}"),
            "coverage, every elite scored again on the grown body": ("coverage_after", "{:.3f}"),
            "best gait (`best_ever`, m)": ("best_before", "{:.2f}")}
    for label, (key, fmt) in rows.items():
        c = compared[key]
        line = (f"| {label} | {fmt.format(float(c['median_against']))} | {fmt.format(float(c['median']))} | "
                f"{float(c['p']):.3f} | {float(c['a12']):.2f} |")
        assert line in doc, line
