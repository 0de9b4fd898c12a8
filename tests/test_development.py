"""Developments on the real engines and learners: the three families from the config, bodies
that develop within an episode (read back from the engine), individuals of one batch on
different bodies, and the paper's schedule as the special case it is."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from morphdev.development import ramp
from morphdev.experiment import build_development, plan, run_experiment
from morphdev.plugins import get_registry
from morphdev.replay import compose_config

ENGINES = ["mujoco", "pybullet", "dart"]


def composed(*overrides: str):
    return compose_config(["record=false", "progress=false", *overrides])


def history(run_dir) -> list[dict]:
    with open(run_dir / "history.csv") as f:
        return list(csv.DictReader(f))


def parts(*overrides: str):
    """The plan, morphology and development of a composed config."""
    p = plan(composed(*overrides))
    registry = get_registry()
    morphology = registry.entry("morphology", p.names["morph"]).factory(p.configs["morph"])
    growth = registry.entry("growth", p.names["growth"]).factory(p.configs["growth"])
    return p, morphology, build_development(p, morphology, growth)


def simulator(p):
    return p.spec().build()


def extensions(trajectory, body) -> np.ndarray:
    """Each growth joint's extension (m) at each recorded step [T, G], read back from the
    engine's link poses: the legged family's tibia centre sits 0.05 m + extension below its
    femur centre, along the leg."""
    names = trajectory.link_names
    out = []
    for joint in body.growth_joints:
        leg = joint.name.removesuffix("_extend")
        femur, tibia = names.index(f"{leg}_femur"), names.index(f"{leg}_tibia")
        gap = np.linalg.norm(trajectory.positions[:, tibia] - trajectory.positions[:, femur], axis=1)
        out.append(gap - 0.05)
    return np.array(out).T


@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES)
def test_a_leg_follows_an_individuals_evolved_lifetime_ramp(engine):
    """development=evolved with per-leg genes: each leg's length, read back from the engine
    at every control step, follows the individual's own ramp from its start to its end."""
    p, morphology, development = parts(f"sim={engine}", "development=evolved", "development.per_joint=true",
                                       "growth=constant")
    genes = np.array([[0.1, 0.3, 0.0, 0.2, 0.9, 0.6, 1.0, 0.5]])  # start per leg, then end per leg
    lives = development.lifetimes(0, 1, genes)
    body, growth = lives.individual(0)
    sim = simulator(p)
    try:
        targets = np.zeros((p.run.episode.control_steps, body.n_controls))
        trajectory = sim.trajectory(lives.body, targets, growth=growth)
        tol = sim.growth_ramp_tol
    finally:
        sim.close()
    stroke = p.configs["morph"].stroke
    expected = ramp(genes[0, :4], genes[0, 4:], p.run.episode.control_steps) * stroke
    measured = extensions(trajectory, lives.body)
    assert measured[0] == pytest.approx(genes[0, :4] * stroke, abs=tol)  # the start, before any step
    assert np.max(np.abs(measured[1:] - expected)) < tol
    assert measured[-1] - measured[0] == pytest.approx((genes[0, 4:] - genes[0, :4]) * stroke, abs=2 * tol)


@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES)
def test_two_individuals_of_one_batch_get_their_own_bodies(engine):
    """Different genes, one batch: each episode starts at its own height with its own legs,
    and two individuals with the same genes and controls score alike."""
    p, morphology, development = parts(f"sim={engine}", "development=evolved", "growth=constant",
                                       "evaluator=serial")
    genes = np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]])  # short legs, long legs, short again
    lives = development.lifetimes(0, 3, genes)
    assert lives.growth.start_height[1] > lives.growth.start_height[0]
    assert np.all(lives.growth.start[1] > lives.growth.start[0])
    sim = simulator(p)
    try:
        k = p.run.episode.control_steps
        trot = np.sin(np.arange(k) * 0.8)[:, None] * np.resize([0.4, -0.4], lives.body.n_controls)
        raw = sim.simulate_batch(lives.body, np.stack([trot] * 3), growth=lives.growth)
        short, long_ = lives.individual(0)[0], lives.individual(1)[0]
        fixed = sim.simulate_batch(short, trot[None])
    finally:
        sim.close()
    assert raw.front_start[1, 2] > raw.front_start[0, 2]  # the long-legged body starts higher
    assert not np.allclose(raw.front_end[0], raw.front_end[1])  # and walks another gait
    tol = 0.0 if sim.deterministic == "bitwise" else float(sim.deterministic)
    assert np.abs(raw.front_end[0] - raw.front_end[2]).max() <= tol
    # An individual whose genes do not change its body within the episode is the fixed body.
    assert np.abs(raw.front_end[0] - fixed.front_end[0]).max() <= max(tol, 1e-9)
    assert long_.start_height == pytest.approx(float(lives.growth.start_height[1]))


@pytest.mark.slow
def test_the_schedule_is_the_lifetime_that_does_not_change():
    """A lifetime from stage 1 to stage 1 is the paper's reference (growth=none), bit for bit."""
    def run(tmp, *overrides):
        run_experiment(plan(composed("generations=3", "learner.population=8", *overrides)), tmp)
        return [{k: v for k, v in r.items() if k in ("best", "median", "mean", "q25", "q75", "leg_length_m")}
                for r in history(tmp)]

    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
        reference = run(Path(a), "growth=none")
        lifetime = run(Path(b), "development=lifetime", "growth=constant", "development.start=[1.0]",
                       "development.end=[1.0]")
    assert reference == lifetime


# Every family on every engine, and every learner with every family (a Latin square: each
# engine meets each learner once per family).
SQUARE = [(family, engine, learner)
          for i, family in enumerate(["schedule", "lifetime", "evolved"])
          for j, engine in enumerate(ENGINES)
          for learner in [["neat", "multineat", "cmaes"][(i + j) % 3]]]


@pytest.mark.slow
@pytest.mark.parametrize("family,engine,learner", SQUARE, ids=["-".join(s) for s in SQUARE])
def test_every_family_runs_on_every_engine_with_every_learner(family, engine, learner, tmp_path):
    growth = ["growth.until=2"] if family == "schedule" else ["growth=constant"]
    cfg = composed(f"development={family}", f"sim={engine}", f"learner={learner}", *growth, "generations=3",
                   "learner.population=6", "evaluator=serial")
    run_experiment(plan(cfg), tmp_path)
    rows = history(tmp_path)
    assert len(rows) == 3 and all(np.isfinite(float(r["best"])) for r in rows)
    best = json.loads((tmp_path / "best.json").read_text())
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["names"]["development"] == family and "development" in best
    if family == "schedule":
        assert not any(k.startswith("dev_") for k in rows[0])
        assert [float(r["stage"]) for r in rows] == [0.0, 0.5, 1.0]
        return
    start = [float(r["dev_start_leg_length_m_median"]) for r in rows]
    end = [float(r["dev_end_leg_length_m_median"]) for r in rows]
    assert all(0.10 - 1e-12 <= v <= 0.175 + 1e-12 for v in start + end)  # the morphology's bounds
    if family == "lifetime":
        assert start == [0.1] * 3 and end == [0.175] * 3
        return
    individual = best["development"]["individual"]
    assert set(individual["genes"]) == {"start", "end"}
    assert best["controller"]["development_genes"] == [individual["genes"]["start"], individual["genes"]["end"]]
    assert individual["start_leg_length_m"][0] == pytest.approx(0.10 + 0.075 * individual["genes"]["start"])


@pytest.mark.slow
def test_the_recording_shows_the_body_growing_and_replay_repeats_the_individuals_own(tmp_path):
    """A run of evolved lifetimes: its rerun recording's best episode shows the legs
    lengthening within the episode (the tibia moving away from the femur), and replay
    re-simulates the best individual's own development to the stored fitness."""
    from morphdev.replay import replay
    from morphdev_plugins.rerun.reader import read_episodes

    cfg = compose_config(["progress=false", "development=lifetime", "growth=constant", "generations=2",
                          "learner.population=6", "record.every=1"])
    run_experiment(plan(cfg), tmp_path)
    episode = read_episodes(tmp_path / "recording.rrd")[1]
    gap = np.linalg.norm(episode.centers[:, 3] - episode.centers[:, 2], axis=1) - 0.05  # leg0l: femur 2, tibia 3
    assert gap[0] == pytest.approx(0.0, abs=0.003) and gap[-1] == pytest.approx(0.075, abs=0.003)
    assert np.all(np.diff(gap) > -0.002)  # it only grows

    evolved = tmp_path / "evolved"
    cfg = compose_config(["progress=false", "record=false", "development=evolved", "growth=constant",
                          "generations=2", "learner.population=6", "learner=cmaes"])
    run_experiment(plan(cfg), evolved)
    (evolved / ".hydra").mkdir()
    (evolved / ".hydra" / "overrides.yaml").write_text(
        "- development=evolved\n- growth=constant\n- learner=cmaes\n- learner.population=6\n")
    out = replay(evolved, [], record=False)
    assert out["fitness"] == out["stored"]


def test_help_lists_the_developments_and_their_keys():
    from morphdev.__main__ import help_text

    text = help_text([])
    assert "development: evolved, evolved_per_joint, evolved_static, lifetime, schedule" in text
    assert "development=schedule (development plugin schedule):\n  (no keys)" in text
    text = help_text(["development=lifetime"])
    assert "development.start=[0.0]" in text and "development.end=[1.0]" in text


@pytest.mark.slow  # three short runs, one with two worker processes
@pytest.mark.parametrize("engine", ["pybullet", "dart"])
def test_a_lifetime_development_runs_alike_serial_and_in_a_pool(engine, tmp_path):
    """development=lifetime (legs 0.10 -> 0.175 m within every episode) through the real
    generation loop on an engine the pool runs: the serial evaluator and a pool of two
    workers (each handed its slice of the plan) give the same history, which is not the
    fixed-body run's."""
    from tests.conftest import run_history

    common = [f"sim={engine}", "growth=constant", "generations=2", "learner.population=6"]
    serial = run_history([*common, "development=lifetime", "evaluator=serial"], tmp_path / "serial")
    pool = run_history([*common, "development=lifetime", "evaluator=pool", "evaluator.workers=2"], tmp_path / "pool")
    fixed = run_history([*common, "evaluator=serial"], tmp_path / "fixed")  # development=schedule
    assert len(serial) == 2 and serial == pool
    assert [float(r["dev_end_leg_length_m_median"]) for r in serial] == pytest.approx([0.175, 0.175])
    assert all(int(r["unstable"]) == 0 for r in serial)
    assert [r["median"] for r in serial] != [r["median"] for r in fixed]
