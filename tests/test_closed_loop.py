"""Closed loop end to end: ``learner.closed_loop=true`` through the CLI on every engine.

A closed-loop controller gets, each control step, the two open-loop inputs and then the
controlled joints' positions (``morphdev.learner.input_size``). The runs here are real and
tiny: they check the learner was built with that many inputs (best.json), that every
generation was stored (history.csv) and that replaying best.json on the same engine scores
what the run scored.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from morphdev.learner import OPEN_LOOP_INPUTS, input_size

GENERATIONS = 3
CLOSED = "learner.closed_loop=true"


def run_dir(tmp_path: Path) -> Path:
    """The one run directory a CLI call made under tmp_path/outputs."""
    dirs = [p.parent for p in tmp_path.glob("outputs/*/*/best.json")]
    assert len(dirs) == 1, dirs
    return dirs[0]


def closed_loop_run(cli, tmp_path: Path, *overrides: str) -> tuple[Path, dict]:
    res = cli(CLOSED, f"generations={GENERATIONS}", "record=false", *overrides)
    assert res.returncode == 0, res.stderr[-2000:]
    path = run_dir(tmp_path)
    with open(path / "history.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["generation"]) for r in rows] == list(range(GENERATIONS))
    assert all(int(r["unstable"]) == 0 for r in rows)
    return path, json.loads((path / "best.json").read_text())


def assert_replay_reproduces(path: Path, best: dict) -> None:
    """Replaying best.json in this process on the run's engine gives the stored fitness."""
    from morphdev.replay import replay

    out = replay(path, [], record=False)
    assert out["sim"] == best["sim"]
    assert not out["unstable"]
    assert out["fitness"] == pytest.approx(best["fitness"], abs=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("sim", ["mujoco", "pybullet", "dart"])
def test_cmaes_closed_loop_run_on_every_engine(cli, tmp_path, sim):
    pytest.importorskip("torch")
    pytest.importorskip("cma")
    path, best = closed_loop_run(cli, tmp_path, "learner=cmaes", "learner.population=6", f"sim={sim}")
    arch = best["controller"]["architecture"]
    # the quadruped: a swing and a lift joint per leg, every one observed
    assert arch["n_outputs"] == 2 * best["legs"] == 8
    assert arch["n_inputs"] == OPEN_LOOP_INPUTS + arch["n_outputs"] == 10
    assert arch["closed_loop"] is True
    assert_replay_reproduces(path, best)


@pytest.mark.slow
def test_neat_closed_loop_run(cli, tmp_path):
    pytest.importorskip("neat")
    path, best = closed_loop_run(cli, tmp_path, "learner=neat", "learner.population=10", "sim=mujoco")
    controller = best["controller"]
    assert len(controller["input_keys"]) == OPEN_LOOP_INPUTS + len(controller["output_keys"]) == 10
    assert controller["closed_loop"] is True
    assert_replay_reproduces(path, best)


@pytest.mark.slow
def test_multineat_closed_loop_run(cli, tmp_path):
    pytest.importorskip("multineat")
    path, best = closed_loop_run(cli, tmp_path, "learner=multineat", "learner.population=10", "sim=mujoco")
    controller = best["controller"]
    assert controller["n_inputs"] == OPEN_LOOP_INPUTS + controller["n_outputs"] == 10
    inputs = [n for n in controller["genome"]["neurons"] if n["type"] in ("input", "bias")]
    assert len(inputs) == 10
    assert controller["closed_loop"] is True
    assert_replay_reproduces(path, best)


def test_input_size_counts_the_observation_only_in_closed_loop():
    class Open:
        pass

    class Closed:
        closed_loop = True

    assert input_size(Open(), 12) == OPEN_LOOP_INPUTS == 2
    assert input_size(Closed(), 12) == 14


def _policy_of(learner: str, n_inputs: int):
    from morphdev.plugins import get_registry

    section = {"population": 6, "closed_loop": True}
    built = get_registry().build("learner", learner, section, prefix="learner", n_inputs=n_inputs, n_outputs=8, seed=1)
    candidates = built.ask()
    assert candidates.open_loop is False
    return candidates.policy(0)


@pytest.mark.parametrize("learner,library", [("cmaes", "torch"), ("neat", "neat"), ("multineat", "multineat")])
def test_a_policy_refuses_an_input_vector_of_another_length(learner, library):
    pytest.importorskip(library)
    act = _policy_of(learner, 10)
    out = act(np.linspace(-1.0, 1.0, 10))
    assert out.shape == (8,) and np.all((out >= 0) & (out <= 1))
    for wrong in (2, 9, 11):  # the open-loop inputs alone; one observation too few or too many
        with pytest.raises(ValueError, match=f"{wrong} inputs for a"):
            act(np.zeros(wrong))


@pytest.mark.slow
def test_harmonics_are_refused_in_closed_loop(cli):
    res = cli("learner=cmaes", CLOSED, "learner.features=harmonics", "generations=1")
    assert res.returncode == 2
    assert "learner.features=harmonics is open loop only" in res.stderr
