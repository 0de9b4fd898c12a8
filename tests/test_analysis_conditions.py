"""The conditions analyzer (``--analyzer conditions``) on two small real sweeps: the paper's
schedule at G = 0 and 3, and three developments with growth=constant."""
from __future__ import annotations

import csv

import pytest

from morphdev.analyze import main as analyze_main
from tests.conftest import run_cli

pytestmark = pytest.mark.slow  # two sweeps of real runs in subprocesses

COMMON = ["learner=cmaes", "'seed=range(3)'", "generations=4", "learner.population=6", "record=false",
          "progress=false"]


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    root = tmp_path_factory.mktemp("conditions")
    for name, args in (("paper", ["growth.until=0,3"]),
                       ("developments", ["development=evolved_static,evolved_per_joint,lifetime", "growth=constant"])):
        r = run_cli("-m", *args, *[a.strip("'") for a in COMMON], f"hydra.sweep.dir={root / name}", cwd=root,
                    timeout=600)
        assert r.returncode == 0, r.stderr[-3000:]
    return root


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_conditions_are_compared_with_the_reference_and_the_baseline(sweeps, tmp_path):
    out = tmp_path / "an"
    analyze_main([str(sweeps / "paper"), str(sweeps / "developments"), "--analyzer", "conditions",
                  "--set", "baseline=development=schedule, G = 3", "--out", str(out)])
    rows = {r["condition"]: r for r in read(out / "stats.csv")}
    assert set(rows) == {"development=schedule, G = 0", "development=schedule, G = 3", "development=lifetime",
                         "development=evolved_static", "development=evolved_per_joint"}
    assert all(r["n"] == "3" for r in rows.values())
    assert rows["development=schedule, G = 0"]["p_ref"] == "" and rows["development=schedule, G = 3"]["p_base"] == ""
    for name, r in rows.items():
        if name != "development=schedule, G = 0":
            assert 0.0 < float(r["p_ref"]) <= 1.0 and 0.0 <= float(r["a12_ref"]) <= 1.0
            assert float(r["p_ref_holm"]) >= float(r["p_ref"])
    report = (out / "report.md").read_text()
    assert "`development=schedule, G = 0` (reference)" in report and "## Development over generations" in report
    assert "start_leg0l_extend_leg_length_m" in report  # the per-leg values of the per-joint evolved condition
    for fig in ("fitness_quadruped.png", "final_quadruped.png", "development_quadruped.png"):
        assert (out / fig).stat().st_size > 0
    again = tmp_path / "again"
    again.mkdir()
    (again / "runs.csv").write_bytes((out / "runs.csv").read_bytes())
    analyze_main([str(again / "runs.csv"), "--analyzer", "conditions", "--set", "baseline=development=schedule, G = 3",
                  "--out", str(again)])
    assert (again / "report.md").read_text() == report
    assert (again / "stats.csv").read_text() == (out / "stats.csv").read_text()


def test_more_history_columns_are_compared_each_in_a_table_of_its_own(sweeps, tmp_path, capsys):
    out = tmp_path / "an"
    analyze_main([str(sweeps / "paper"), "--analyzer", "conditions", "--set", "baseline=''",
                  "--set", "columns=[median,evaluations]", "--out", str(out)])
    medians = {r["condition"]: r for r in read(out / "stats_median.csv")}
    assert set(medians) == {"development=schedule, G = 0", "development=schedule, G = 3"}
    finals = {}
    for row in read(out / "runs.csv"):
        if row["generation"] == "3":
            finals.setdefault(row["until"], []).append(float(row["median"]))
    import numpy as np
    assert float(medians["development=schedule, G = 3"]["median"]) == pytest.approx(np.median(finals["3"]))
    assert 0.0 < float(medians["development=schedule, G = 3"]["p_ref"]) <= 1.0
    report = (out / "report.md").read_text()
    assert "## Final `median` per condition" in report and "## Final `evaluations` per condition" in report
    assert (out / "median_quadruped.png").stat().st_size > 0
    with pytest.raises(SystemExit) as stop:
        analyze_main([str(sweeps / "paper"), "--analyzer", "conditions", "--set", "baseline=''",
                      "--set", "columns=[qd_score]", "--out", str(tmp_path / "bad")])
    assert stop.value.code == 2 and "'qd_score' is not a history column" in capsys.readouterr().err


def test_an_unknown_reference_names_the_conditions(sweeps, tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        analyze_main([str(sweeps / "developments"), "--analyzer", "conditions", "--out", str(tmp_path)])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "no such condition" in err and "development=lifetime" in err


def test_robustness_replays_each_run_and_the_report_tabulates_it(sweeps, tmp_path):
    from morphdev.robustness import main as robustness_main

    rob = tmp_path / "rob.csv"
    runs = [sweeps / "developments" / "0", sweeps / "developments" / "6"]  # evolved_static, lifetime seed 0
    assert robustness_main([*map(str, runs), "--perturb", "slippery=morph.friction=0.5", "--perturb",
                            "longer=morph.segment_length=0.055", "--out", str(rob)]) == 0
    rows = read(rob)
    assert [(r["perturbation"], r["overrides"]) for r in rows[:2]] == [
        ("slippery", "morph.friction=0.5"), ("longer", "morph.segment_length=0.055")]
    for r in rows:
        assert float(r["kept"]) == pytest.approx(float(r["forward"]) / float(r["unperturbed"]))
        assert float(r["forward"]) != float(r["unperturbed"])  # the perturbation changed the gait's outcome
    out = tmp_path / "an"
    analyze_main([str(sweeps / "developments"), "--analyzer", "conditions", "--set",
                  "reference=development=lifetime", "--set", "baseline=''", "--set", f"robustness={rob}",
                  "--out", str(out)])
    report = (out / "report.md").read_text()
    assert "### slippery (`morph.friction=0.5`)" in report and "| development=evolved_static | 1 |" in report
    assert {r["condition"] for r in read(out / "robustness.csv")} == {"development=evolved_static",
                                                                        "development=lifetime"}


def test_robustness_refuses_what_is_not_a_run(tmp_path, capsys):
    from morphdev.robustness import main as robustness_main

    with pytest.raises(SystemExit) as stop:
        robustness_main([str(tmp_path)])
    assert stop.value.code == 2 and "no finished run" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        robustness_main([str(tmp_path), "--perturb", "nothing"])
