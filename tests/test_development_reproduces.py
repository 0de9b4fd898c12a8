"""The paper's development (``development=schedule``, the default) reproduces the committed
study's histories: the first generations of fidelity run (a) (MultiNEAT, the authors' robots
and servo on MuJoCo; docs/results/paper_quadruped), a reference and a growing run, every
history column but the wall time.

Within 1e-6 (relative), not bit for bit: the committed runs were simulated on another
machine, and MuJoCo's floating-point sums differ in their last bits between builds and
processors (the code before developments were a group gives the same last-bit differences
here). Bit for bit, old code against new on one machine, is what docs/development.md
reports as checked.
"""
import csv
from pathlib import Path

import pytest

from morphdev.experiment import plan, run_experiment
from morphdev.replay import compose_config

pytestmark = pytest.mark.slow  # runs real generations of a population of 50

RUNS = Path(__file__).resolve().parents[1] / "docs" / "results" / "paper_quadruped" / "runs.csv"
GENERATIONS = 4


def committed_rows(until: int, seed: int) -> list[dict]:
    with RUNS.open() as f:
        rows = [r for r in csv.DictReader(f) if r["until"] == str(until) and r["seed"] == str(seed)]
    rows.sort(key=lambda r: int(r["generation"]))
    return rows[:GENERATIONS]


@pytest.mark.parametrize("until,seed", [(0, 0), (60, 1)])
def test_fidelity_run_a_reproduces(until, seed, tmp_path):
    # The committed runs ran before the preset had the authors' preroll and MuJoCo the scenes' moments
    overrides = ["+experiment=paper", "episode.preroll_steps=0", "sim.inertia=auto", "morph=quadruped",
                 f"growth.until={until}", f"seed={seed}", f"generations={GENERATIONS}", "record=false",
                 "progress=false", "hydra.mode=RUN"]
    cfg = compose_config(overrides)
    assert cfg.development.name == "schedule"  # the default: the paper's
    run_experiment(plan(cfg), tmp_path)
    with (tmp_path / "history.csv").open() as f:
        ours = list(csv.DictReader(f))
    theirs = committed_rows(until, seed)
    assert len(ours) == len(theirs) == GENERATIONS
    columns = ["generation", "stage", "leg_length_m", "best", "best_ever", "median", "mean", "q25", "q75",
               "evaluations", "unstable"]
    for a, b in zip(ours, theirs):
        for c in columns:
            assert float(a[c]) == pytest.approx(float(b[c]), rel=1e-6, abs=1e-9), (a["generation"], c)
