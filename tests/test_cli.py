"""The command line, end to end in a subprocess, on the real MuJoCo engine and NEAT."""
import csv
import json

import pytest

TINY = ("generations=3", "learner.population=6")


def history(run_dir):
    with open(run_dir / "history.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def test_tiny_run_writes_the_run_files(cli, tmp_path):
    run = tmp_path / "run"
    out = cli(*TINY, "growth.until=2", f"hydra.run.dir={run}")
    assert out.returncode == 0, out.stderr
    rows = history(run)
    assert [int(r["generation"]) for r in rows] == [0, 1, 2]
    assert [float(r["stage"]) for r in rows] == [0.0, 0.5, 1.0]
    assert [float(r["leg_length_m"]) for r in rows] == pytest.approx([0.10, 0.1375, 0.175])
    for r in rows:
        assert float(r["q25"]) <= float(r["median"]) <= float(r["q75"]) <= float(r["best"])
    assert [int(r["evaluations"]) for r in rows] == [6, 12, 18]
    assert out.stdout.count("gen ") == 3 and "stage" in out.stdout and "median" in out.stdout
    best = json.loads((run / "best.json").read_text())
    assert best["fitness"] == max(float(r["best"]) for r in rows)
    assert best["controller"]
    summary = json.loads((run / "summary.json").read_text())
    assert summary["seed"] == 0 and summary["final_best"] == float(rows[-1]["best"])
    assert {"morphdev", "engine", "learner_library"} <= set(summary["versions"])
    assert (run / ".hydra" / "config.yaml").exists()


def test_octopod_command_of_the_issue(cli, tmp_path):
    run = tmp_path / "octo"
    out = cli("sim=mujoco", "morph=octopod", "growth.until=100", "generations=5", "learner.population=10",
              "seed=3", f"hydra.run.dir={run}")
    assert out.returncode == 0, out.stderr
    rows = history(run)
    assert [float(r["stage"]) for r in rows] == pytest.approx([min(g / 100, 1) for g in range(5)])


def test_two_seeded_runs_are_identical(cli, tmp_path):
    for name in ("a", "b"):
        assert cli(*TINY, "seed=7", f"hydra.run.dir={tmp_path / name}").returncode == 0
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]  # noqa: E731
    assert strip(history(tmp_path / "a")) == strip(history(tmp_path / "b"))
    assert (tmp_path / "a" / "best.json").read_text() == (tmp_path / "b" / "best.json").read_text()


@pytest.mark.parametrize("reference", [("growth=none",), ("growth.until=0",)])
def test_reference_has_full_legs_from_generation_0(cli, tmp_path, reference):
    run = tmp_path / "ref"
    assert cli("generations=2", "learner.population=4", *reference, f"hydra.run.dir={run}").returncode == 0
    assert [float(r["leg_length_m"]) for r in history(run)] == pytest.approx([0.175, 0.175])


def test_help_shows_groups_and_options(cli):
    out = cli("--help")
    assert out.returncode == 0
    for word in ("sim:", "morph:", "growth:", "learner:", "evaluator:", "quadruped", "octopod", "mujoco", "neat"):
        assert word in out.stdout, word


@pytest.mark.parametrize("override,key", [
    ("sim=nosuchengine", "sim=nosuchengine"),
    ("growth.until=-5", "growth.until=-5"),
    ("learner.population=0", "learner.population=0"),
    ("generations=0", "generations=0"),
])
def test_bad_values_are_one_line_errors(cli, override, key):
    out = cli(override)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert key in lines[0] and "Traceback" not in out.stderr
