"""The command line, end to end in a subprocess, on the real MuJoCo engine and NEAT."""
import csv
import json

import pytest

pytestmark = pytest.mark.slow  # each test here starts the CLI or a real run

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
    assert (run / ".hydra" / "config.yaml").exists()


def test_outputs_name_the_options_and_the_body(cli, tmp_path):
    run = tmp_path / "run"
    out = cli("morph=octopod", "growth.until=2", *TINY, f"hydra.run.dir={run}")
    assert out.returncode == 0, out.stderr
    best = json.loads((run / "best.json").read_text())
    assert (best["morph"], best["morph_plugin"], best["legs"]) == ("octopod", "legged", 8)
    assert best["growth"] == {"option": "linear", "until": 2, "ends_at": 2}
    assert best["leg_length_m"] == pytest.approx(0.10 + 0.075 * best["stage"])
    summary = json.loads((run / "summary.json").read_text())
    assert (summary["morph"], summary["legs"], summary["growth"]["option"]) == ("octopod", 8, "linear")
    assert summary["options"]["morph"] == "octopod" and summary["names"]["morph"] == "legged"
    assert list(summary["options"]) == list(summary["names"])  # the same groups, in the same order
    assert (summary["final_stage"], summary["final_leg_length_m"]) == (1.0, pytest.approx(0.175))
    # One version format: library -> version, every value a bare version number.
    versions = summary["versions"]
    assert {"morphdev", "python", "numpy", "mujoco", "neat"} <= set(versions)
    assert all(v[:1].isdigit() and " " not in v for v in versions.values()), versions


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


def test_help_lists_every_key_with_its_range_and_meaning(cli):
    out = cli("--help")
    lines = {line.split()[0]: line for line in out.stdout.splitlines() if line.startswith("  ") and "=" in line}
    assert "(>= 2)" in lines["learner.population=50"] and "genomes per generation" in lines["learner.population=50"]
    assert "generation at which the body is fully grown" in lines["growth.until=60"]
    assert "physics step (s)" in lines["episode.physics_dt=0.005"]
    assert "(N m)" in lines["morph.max_torque=2.5"]
    other = cli("growth=sigmoid", "learner=cmaes", "--help")  # the keys of the options chosen
    assert other.returncode == 0, other.stderr
    assert "  growth.center=60.0" in other.stdout and "  growth.until=" not in other.stdout
    assert "  learner.sigma=" in other.stdout


def test_cfg_job_validates_the_config(cli):
    ok = cli("--cfg", "job", "generations=5")
    assert ok.returncode == 0 and "generations: 5" in ok.stdout, ok.stderr
    bad = cli("--cfg", "job", "generations=0")
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr.strip() == "morphdev: error: generations=0: must be >= 1"


@pytest.mark.parametrize("override,line", [
    ("learner.populaton=10", "learner.populaton=10: learner=neat has no key 'populaton'; did you mean learner.population?"),
    ("generation=5", "generation=5: the top level has no key 'generation'; did you mean generations?"),
    ("lerner.population=5", "lerner.population=5: the top level has no key 'lerner'; did you mean learner.population?"),
    ("+learner.populaton=10", "learner.populaton: unknown key; did you mean learner.population?"),
])
def test_an_unknown_key_names_its_closest_match(cli, override, line):
    out = cli(override)
    assert out.returncode == 2 and out.stderr.strip() == f"morphdev: error: {line}"


def test_a_key_the_option_fixes_points_to_the_options_that_have_it(cli):
    out = cli("growth=none", "growth.until=60")
    assert out.returncode == 2
    assert out.stderr.strip() == ("morphdev: error: growth.until=60: growth=none has no until to set (always 0: no "
                                  "development); use growth=linear growth.until=60 (or growth=onset)")


def test_growth_that_outlasts_the_run_is_a_one_line_note(cli, tmp_path):
    out = cli("morph=octopod", "growth.until=100", *TINY, f"hydra.run.dir={tmp_path / 'run'}")
    assert out.returncode == 0, out.stderr
    notes = [line for line in out.stdout.splitlines() if "note:" in line]
    assert notes == ["morphdev: note: growth=linear (until=100) ends at generation 100, after this run's last "
                     "generation 2 (generations=3): the body stops at stage 0.020; generations=101 or more grows "
                     "it fully"]
    full = cli(*TINY, "growth.until=2", f"hydra.run.dir={tmp_path / 'full'}")
    assert "note:" not in full.stdout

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
