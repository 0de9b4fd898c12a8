"""episode.fall: an episode that ends, or scores 0, when the body tips past an angle or its
root touches the ground. Off by default (episode.fall=none: nothing changes); judged by the
core on the root's path, which every engine reports the same way."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from morphdev.config import ConfigError
from morphdev.episode import EpisodeConfig, fallen_at, fitness_from, front_on_path, score_falls
from morphdev.experiment import make_part, plan
from morphdev.replay import compose_config
from morphdev.simulator import BatchResult

ENGINES = ("mujoco", "pybullet", "dart", "ode")
# Two legs at the front of the body: on zero targets it tips back onto its rear end.
TIPS = ["morph.legs=2", "morph.pair_x=[0.145]"]


def engine(name: str, overrides: list[str]):
    if name == "ode":
        from morphdev_plugins.ode import binding

        try:
            binding.load()
        except binding.OdeMissing as err:
            pytest.skip(str(err))
    p = plan(compose_config([*overrides, f"sim={name}"]))
    return p, make_part(p, "morphology", "morph"), p.spec().build()


def pose(z: float, tilt_deg: float = 0.0, x: float = 0.0) -> list[float]:
    """A root frame at height z, turned tilt_deg about +y."""
    half = math.radians(tilt_deg) / 2
    return [x, 0.0, z, math.cos(half), 0.0, math.sin(half), 0.0]


def quadruped():
    return plan(compose_config([])), make_part(plan(compose_config([])), "morphology", "morph").body(0.0)


def test_a_fall_is_the_first_tilt_past_the_angle_or_touch_of_the_ground():
    _, body = quadruped()  # its root: a 0.30 x 0.15 x 0.01 m plate
    upright = [pose(0.089)] * 4
    tipping = [pose(0.089), pose(0.089, 30), pose(0.089, 70), pose(0.089, 80)]
    lying = [pose(0.089), pose(0.05), pose(0.004), pose(0.004)]  # the plate's underside 1 mm above z = 0
    broken = [pose(0.089), [math.nan] * 7, [math.nan] * 7, [math.nan] * 7]
    path = np.array([upright, tipping, lying, broken])
    ep = EpisodeConfig(fall="end")
    assert fallen_at(path, body, ep).tolist() == [-1, 2, 2, -1]
    assert fallen_at(path, body, dataclasses.replace(ep, fall_when="tilt")).tolist() == [-1, 2, -1, -1]
    assert fallen_at(path, body, dataclasses.replace(ep, fall_when="tilt", fall_angle=25)).tolist() == [-1, 1, -1, -1]
    # tilted 30 degrees, the plate's lower end is 0.089 - 0.15 sin 30 - 0.005 cos 30 = 0.0097 m up
    assert fallen_at(path, body, dataclasses.replace(ep, fall_when="touch", fall_height=0.0098)).tolist() == [-1, 1, 2, -1]
    assert fallen_at(path, body, dataclasses.replace(ep, fall_when="touch")).tolist() == [-1, 2, 2, -1]


def test_end_scores_where_the_front_was_at_the_fall_zero_scores_nothing():
    _, body = quadruped()
    start = front_on_path(np.array([pose(0.089)] * 3), body)
    path = np.array([[pose(0.089, 0, 0.0), pose(0.089, 0, 0.2), pose(0.089, 0, 0.4)],
                     [pose(0.089, 0, 0.0), pose(0.089, 80, 0.1), pose(0.004, 90, 0.5)],
                     [pose(0.089, 0, 0.0), pose(0.089, 80, 0.1), [math.nan] * 7]])
    raw = BatchResult(front_start=start, front_end=front_on_path(path[:, -1], body),
                      unstable=np.array([False, False, True]), root_path=path)
    for fall in ("end", "zero"):
        ep = EpisodeConfig(fall=fall)
        fitness, unstable = fitness_from(raw.front_start, raw.front_end, raw.unstable, ep, body.front_x0)
        scored, fell = score_falls(fitness, unstable, raw, body, ep)
        assert fell.tolist() == [False, True, False]  # an unstable episode is scored as one, not as a fall
        assert scored[0] == pytest.approx(body.front_x0 + 0.4) and scored[2] == ep.unstable_fitness
        if fall == "zero":
            assert scored[1] == 0.0
        else:  # the head where it was after the first control step: 0.1 m on, tipped 80 degrees back
            tipped = front_on_path(path[1, 1], body)
            assert scored[1] == pytest.approx(body.front_x0 + tipped[0] - start[1, 0])
            assert scored[1] < fitness[1]  # it went on 0.5 m lying on its back
    with pytest.raises(RuntimeError, match="no root path"):
        score_falls(fitness, unstable, dataclasses.replace(raw, root_path=None), body, EpisodeConfig(fall="end"))


@pytest.mark.parametrize("name", ENGINES)
def test_every_engine_reports_the_roots_path_and_the_tipping_body_falls(name):
    """The root path's first entry is the start pose, and the front point on its last entry is
    the engine's own front_end, on every engine: the core judges falls alike everywhere."""
    for overrides, falls in ((TIPS, True), ([], False)):
        p, morphology, sim = engine(name, [*overrides, "episode.fall=end", "episode.control_steps=12"])
        try:
            body = morphology.body(1.0)
            raw = sim.simulate_batch(body, np.zeros((2, 12, body.n_controls)))
        finally:
            sim.close()
        assert raw.root_path.shape == (2, 13, 7) and not raw.unstable.any()
        assert raw.root_path[:, 0] == pytest.approx(np.array([[0, 0, body.start_height, 1, 0, 0, 0]] * 2))
        assert front_on_path(raw.root_path[:, -1], body) == pytest.approx(raw.front_end, abs=1e-9)
        at = fallen_at(raw.root_path, body, p.run.episode)
        assert (at >= 0).all() if falls else (at == -1).all(), (name, at)


@pytest.mark.slow
@pytest.mark.parametrize("name", ENGINES)
def test_a_run_with_falls_counts_them_and_scores_them(name, tmp_path):
    from morphdev.experiment import run_experiment

    rows = {}
    for fall in ("none", "end", "zero"):
        p, _, sim = engine(name, [*TIPS, f"episode.fall={fall}", "generations=2", "learner.population=6",
                                  "record=false", "progress=false", "evaluator=serial"])
        sim.close()
        run_experiment(p, tmp_path / fall)
        import csv

        with open(tmp_path / fall / "history.csv", newline="") as fh:
            rows[fall] = list(csv.DictReader(fh))
    assert "fallen" not in rows["none"][0]  # without falls, history.csv's columns are as they were
    for fall in ("end", "zero"):
        assert [int(r["fallen"]) for r in rows[fall]] == [6, 6], (name, fall)  # this body falls whatever it does
    assert all(float(r["best"]) == 0.0 for r in rows["zero"])
    assert all(float(r["best"]) < float(n["best"]) for r, n in zip(rows["end"], rows["none"]))


def test_without_falls_nothing_is_asked_of_the_engine_and_the_fingerprint_is_the_old_one():
    from morphdev import checkpoint

    p, morphology, sim = engine("mujoco", ["episode.control_steps=4"])
    try:
        body = morphology.body(0.0)
        assert sim.simulate_batch(body, np.zeros((1, 4, body.n_controls))).root_path is None
    finally:
        sim.close()
    config = {"generations": 3, "episode": {"control_steps": 30, "fitness": "head_x"}}
    with_keys = {**config, "episode": {**config["episode"], "fall": "none", "fall_when": "tilt_or_touch",
                                       "fall_angle": 60.0, "fall_height": 0.005}}
    assert checkpoint.fingerprint(with_keys) == checkpoint.fingerprint(config)  # runs from before still resume
    with_fall = {**with_keys, "episode": {**with_keys["episode"], "fall": "end"}}
    assert checkpoint.fingerprint(with_fall) != checkpoint.fingerprint(config)


@pytest.mark.parametrize("overrides,line", [
    (["episode.fall=maybe"], "episode.fall=maybe: choose one of: none, end, zero"),
    (["episode.fall=end", "episode.fall_when=roll"], "episode.fall_when=roll: choose one of: tilt_or_touch, tilt, touch"),
    (["episode.fall=end", "episode.fall_angle=0"], "episode.fall_angle=0.0: must be > 0 and <= 180 (degrees)"),
    (["episode.fall=end", "episode.fall_height=-0.1"], "episode.fall_height=-0.1: must be >= 0 (m)"),
    (["episode.fall=end", "episode.fall_height=0.1"],
     "episode.fall_when=tilt_or_touch: morphology legged's root link starts 84.0 mm above the ground at stage 0, "
     "within episode.fall_height=0.1 m: every episode would count as fallen from its start; use "
     "episode.fall_when=tilt, or a lower episode.fall_height"),
])
def test_bad_fall_settings_are_one_line(overrides, line):
    with pytest.raises(ConfigError) as err:
        plan(compose_config(overrides))
    assert str(err.value) == line


def test_a_simulator_that_reports_no_root_path_is_refused(monkeypatch):
    from morphdev.plugins import get_registry

    factory = get_registry().entry("simulator", "mujoco").factory
    monkeypatch.setattr(factory, "reports_root_path", False)
    with pytest.raises(ConfigError, match=r"^episode.fall=zero: sim=mujoco does not report its root's path, which a "
                                          r"fall is judged on; use episode.fall=none, or sim=dart or sim=ode or "
                                          r"sim=pybullet$"):
        plan(compose_config(["episode.fall=zero"]))


@pytest.mark.slow
def test_worker_processes_carry_the_root_path_back():
    """A pool's workers return each slice's root path with its fronts: the same scores as serial."""
    scores = {}
    for evaluator in ("serial", "pool"):
        p, morphology, sim = engine("pybullet", [*TIPS, "episode.fall=end", f"evaluator={evaluator}",
                                                 "evaluator.workers=2" if evaluator == "pool" else "seed=0"])
        sim.close()
        body = morphology.body(1.0)
        ev = make_part(p, "evaluator", "evaluator", spec=p.spec())
        try:
            rng = np.random.default_rng(0)
            targets = rng.uniform(-1, 1, (5, p.run.episode.control_steps, body.n_controls))
            raw = ev.simulate(body, targets)
        finally:
            ev.close()
        fitness, unstable = fitness_from(raw.front_start, raw.front_end, raw.unstable, p.run.episode, body.front_x0)
        scores[evaluator] = score_falls(fitness, unstable, raw, body, p.run.episode)
    assert scores["pool"][0].tolist() == scores["serial"][0].tolist()
    assert scores["pool"][1].tolist() == scores["serial"][1].tolist() and scores["pool"][1].any()


def test_mujocos_three_batch_paths_report_the_same_root_path():
    from morphdev.plugins import get_registry

    body = get_registry().build("morphology", "legged", {"legs": 4}, prefix="morph").body(0.5)
    targets = np.random.default_rng(1).uniform(-1, 1, (3, 8, body.n_controls))
    paths = {}
    for path in ("rollout", "batch", "python"):
        sim = get_registry().build("simulator", "mujoco", {"batch_path": path}, prefix="sim",
                                   episode=EpisodeConfig(control_steps=8, fall="zero"))
        try:
            paths[path] = sim.simulate_batch(body, targets).root_path
        finally:
            sim.close()
    assert paths["rollout"].shape == (3, 9, 7)
    assert np.array_equal(paths["rollout"], paths["batch"]) and np.array_equal(paths["rollout"], paths["python"])
