"""Resume after kill -9 or Ctrl-C gives the files of an uninterrupted run; refusals are clear."""
import json
import os
import random
import signal
import subprocess
import sys

import pyarrow.compute as pc
import pytest

from morphdev.individuals import committed_generation, read_table
from tests.conftest import run_cli

# Long enough that a run signalled after an early generation is still running when the signal
# lands, even when a loaded machine lets the test read the progress lines late.
GENS = 30


def history(run):
    lines = (run / "history.csv").read_text().splitlines()
    header = lines[0].split(",")
    wall = header.index("wall_s")  # a timing: the one column that differs between runs
    return [[v for i, v in enumerate(line.split(",")) if i != wall] for line in lines]


def _default_ctrl_c() -> None:
    # A shell without job control starts background commands with Ctrl-C ignored, and Python
    # keeps an ignored SIGINT ignored: the run under test gets Ctrl-C as a terminal gives it.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(args, cwd, **popen):
    """``python -m morphdev args`` in the background, its output piped (``popen``: more Popen options)."""
    env = {**os.environ}
    env.pop("HYDRA_FULL_ERROR", None)
    return subprocess.Popen([sys.executable, "-m", "morphdev", *args], cwd=cwd, env=env, preexec_fn=_default_ctrl_c,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen)


def wait_for_generation(proc, k):
    """Read progress lines until generation k (0-based, as in history.csv) is reported.

    The lines count finished generations: ``gen 3/8`` follows generation 2.
    """
    for line in proc.stdout:
        words = line.split()
        if words[:1] == ["gen"] and words[1].startswith(f"{k + 1}/"):
            return
    raise AssertionError(f"run ended before generation {k}: {proc.stderr.read()[-2000:]}")


# Each learner's own history.csv columns, which resume must keep like the core's.
LEARNER_COLUMNS = {"neat": ["species", "compat_threshold", "species_removed"],
                   "multineat": ["species", "compat_threshold", "species_removed"], "cmaes": ["sigma"]}


# The paper's development, and development genes evolved with every learner's genomes.
DEVELOPMENTS = {"schedule": ["growth.until=5"], "evolved": ["development=evolved", "growth=constant"]}


@pytest.mark.slow
@pytest.mark.parametrize("development", list(DEVELOPMENTS))
@pytest.mark.parametrize("learner", ["neat", "cmaes", "multineat"])
def test_kill_9_then_resume_equals_a_straight_run(tmp_path, learner, development):
    args = [f"learner={learner}", f"generations={GENS}", "learner.population=6", *DEVELOPMENTS[development],
            "seed=11", "record=false"]
    straight = tmp_path / "straight"
    assert run_cli(*args, f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    crashed = tmp_path / "crashed"
    k = random.Random(f"{learner}-kill" if development == "schedule" else f"{learner}-{development}-kill").randint(1, 8)
    proc = start([*args, f"hydra.run.dir={crashed}"], tmp_path)
    wait_for_generation(proc, k)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert not (crashed / "summary.json").exists()
    # Killed: exactly the committed generations' individuals, as the straight run has them.
    whole = read_table(straight)
    last = committed_generation(crashed)
    assert last is not None and last >= k - 1
    killed = read_table(crashed)
    assert sorted(set(killed["generation"].to_pylist())) == list(range(last + 1))
    assert killed.equals(whole.filter(pc.less_equal(whole["generation"], last)))
    out = run_cli(*args, f"hydra.run.dir={crashed}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "resuming" in out.stdout
    assert history(crashed) == history(straight)
    # Resumed: one merged individuals.parquet with every generation's rows, as the straight run's.
    assert (crashed / "individuals.parquet").exists() and not (crashed / "individuals").exists()
    resumed = read_table(crashed)
    evaluations = json.loads((crashed / "summary.json").read_text())["evaluations"]
    assert resumed.num_rows == evaluations and resumed.equals(whole)  # a row per evaluated individual
    header = history(crashed)[0]
    dev = [c for c in header if c.startswith("dev_")]  # the development's columns come last
    assert bool(dev) == (development == "evolved")
    assert header[len(header) - len(dev) - len(LEARNER_COLUMNS[learner]):len(header) - len(dev)] == LEARNER_COLUMNS[learner]
    assert all(cell != "" for row in history(crashed)[1:] for cell in row)  # resumed rows keep every cell
    assert (crashed / "best.json").read_text() == (straight / "best.json").read_text()


@pytest.mark.slow
def test_ctrl_c_stops_after_a_clean_checkpoint_and_resume_finishes(tmp_path):
    args = [f"generations={GENS}", "learner.population=6", "seed=5", "record=false"]
    straight = tmp_path / "straight"
    assert run_cli(*args, f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    run = tmp_path / "run"
    proc = start([*args, f"hydra.run.dir={run}"], tmp_path)
    wait_for_generation(proc, 2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "resume" in err and "Traceback" not in err
    saved = json.loads((run / "checkpoint.json").read_text())
    assert saved["generation"] >= 2
    out = run_cli(f"resume={run}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert history(run) == history(straight)


@pytest.mark.slow
def test_finished_run_is_a_no_op_and_another_config_is_refused(tmp_path):
    run = tmp_path / "run"
    args = ["generations=2", "learner.population=4", "record=false", f"hydra.run.dir={run}"]
    assert run_cli(*args, cwd=tmp_path).returncode == 0
    before = (run / "history.csv").read_text()
    again = run_cli(*args, cwd=tmp_path)
    assert again.returncode == 0 and "already finished" in again.stdout
    assert (run / "history.csv").read_text() == before
    other = run_cli(*args, "seed=9", cwd=tmp_path)
    assert other.returncode == 2
    line = other.stderr.strip().splitlines()
    assert len(line) == 1 and "another config" in line[0]
    assert (run / "history.csv").read_text() == before


@pytest.mark.slow
def test_corrupted_checkpoint_is_refused_in_one_line(tmp_path):
    run = tmp_path / "run"
    args = ["generations=3", "learner.population=4", "record=false", f"hydra.run.dir={run}"]
    assert run_cli(*args, cwd=tmp_path).returncode == 0
    (run / "summary.json").unlink()
    (run / "checkpoint.json").write_text('{"format": 1, "generation": ')
    out = run_cli(*args, cwd=tmp_path)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "corrupted" in lines[0] and "Traceback" not in out.stderr


@pytest.mark.slow
@pytest.mark.parametrize("blow_up", [
    # Real NaN physics: stiff, barely damped contacts under RK4 explode within a fraction of a second.
    ("sim.integrator=rk4", "sim.contact_timeconst=1e-5", "sim.contact_dampratio=0.01"),
    # A travel limit below any motion: the core's own "flew away" rule.
    ("episode.max_travel=1e-9",),
], ids=["nan-physics", "travel-limit"])
def test_blown_up_episodes_get_the_worst_fitness_and_are_counted(tmp_path, blow_up):
    run = tmp_path / "run"
    out = run_cli("generations=2", "learner.population=5", "record=false", *blow_up,
                  f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    rows = [line.split(",") for line in (run / "history.csv").read_text().splitlines()]
    header, rows = rows[0], rows[1:]
    for row in rows:
        assert int(row[header.index("unstable")]) == 5
        assert float(row[header.index("best")]) == -10.0


def test_learner_columns_must_be_distinct_and_match_their_values():
    from morphdev.experiment import learner_values
    from morphdev.rundir import HISTORY_FIELDS, history_fields

    assert history_fields("leg_length_m", ("species",)) == [*HISTORY_FIELDS[:2], "leg_length_m",
                                                            *HISTORY_FIELDS[2:], "species"]
    with pytest.raises(ValueError, match="best"):
        history_fields("leg_length_m", ("best",))  # would overwrite the core's column
    with pytest.raises(ValueError, match="stage"):
        history_fields("stage")  # a growth quantity named like a core column

    class Liar:
        history_columns = ("species", "sigma")

        def history_values(self):
            return {"species": 3}

    with pytest.raises(RuntimeError, match="sigma"):
        learner_values(Liar())
