"""A morphology that is not a legged robot: its growth quantity names history.csv's column,
best.json's and summary.json's keys and the progress line, and each of its growth joints is
held at its own setpoint on every engine (and an exported file says so)."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from omegaconf import OmegaConf

from morphdev.body import Body, Joint, Link
from morphdev.episode import EpisodeConfig
from morphdev.morphology import GrowthQuantity, Morphology
from morphdev.plugins import Entry, get_registry

BASE = (0.20, 0.20, 0.04)  # the base box (m)
ARM = 0.10  # an arm's length before it grows (m)
REACH = {"left": 0.05, "right": 0.02}  # how far each arm slides out when fully grown (m)


class Arms(Morphology):
    """A box with an arm sliding out of each side (growth joints, each its own stroke) and a
    tail that swings (the one controlled joint). Its growth quantity is the left arm's length."""

    quantity = GrowthQuantity("arm_length_m", "m", "arm")

    def growth_quantity(self, stage: float) -> float:
        return ARM + stage * REACH["left"]

    def body(self, stage: float) -> Body:
        bx, by, bz = BASE
        links = [Link("base", None, (0.0, 0.0, 0.0), BASE, (0.0, 0.0, 0.0), 1.0)]
        for side, sign in (("left", 1.0), ("right", -1.0)):
            links.append(Link(f"{side}_arm", "base", (0.0, sign * by / 2, 0.0), (0.02, ARM, 0.02),
                              (0.0, sign * ARM / 2, 0.0), 0.05,
                              Joint(f"{side}_slide", "prismatic", (0.0, sign, 0.0), 0.0, 0.06, 50.0, "growth")))
        links.append(Link("tail", "base", (-bx / 2, 0.0, 0.0), (0.08, 0.02, 0.02), (-0.04, 0.0, 0.0), 0.05,
                          Joint("tail_swing", "revolute", (0.0, 0.0, 1.0), -1.0, 1.0, 2.5)))
        return Body("arms", tuple(links), start_height=bz / 2 + 0.001, extension=0.0, front=(bx / 2, 0.0, 0.0),
                    stage=stage, setpoints={f"{s}_slide": stage * r for s, r in REACH.items()})


@pytest.fixture
def arms(monkeypatch):
    """The morphology registered as ``morph: arms`` for this test only."""
    registry = get_registry()
    monkeypatch.setitem(registry._entries, ("morphology", "arms"),
                        Entry("morphology", "arms", Arms, None, "test", "test"))


def test_history_column_and_progress_line_follow_the_morphology(arms, tmp_path, capsys):
    from morphdev.experiment import plan, run_experiment

    cfg = OmegaConf.create({
        "generations": 3, "seed": 0, "progress": True, "record": False,
        "sim": {"name": "mujoco"}, "morph": {"name": "arms"}, "growth": {"name": "linear", "until": 2},
        "learner": {"name": "neat", "population": 6}, "evaluator": {"name": "serial"},
    })
    run = tmp_path / "run"
    run_experiment(plan(cfg), run, OmegaConf.to_container(cfg), bar=False)

    with open(run / "history.csv", newline="") as fh:
        reader = csv.DictReader(fh)
        rows = list(reader)
    assert reader.fieldnames[:4] == ["generation", "stage", "arm_length_m", "best"]
    assert "leg_length_m" not in reader.fieldnames
    assert [float(r["arm_length_m"]) for r in rows] == pytest.approx([0.10, 0.125, 0.15])
    best = json.loads((run / "best.json").read_text())
    assert best["arm_length_m"] == pytest.approx(ARM + best["stage"] * REACH["left"])
    summary = json.loads((run / "summary.json").read_text())
    assert summary["final_arm_length_m"] == pytest.approx(0.15) and "final_leg_length_m" not in summary
    out = capsys.readouterr().out
    assert "gen 2/3  stage 0.500  arm 0.1250 m  best " in out
    assert "; final arm 0.1500 m at stage 1.000; " in out


def test_body_setpoints_are_per_growth_joint():
    body = Arms(None).body(1.0)
    assert body.growth_setpoints == [0.05, 0.02]
    assert body.setpoint("left_slide") == 0.05 and body.setpoint(body.growth_joints[1]) == 0.02
    assert body.key() != Arms(None).body(0.5).key()
    assert body.structure_key() == Arms(None).body(0.5).structure_key()  # the start state only: one model
    with pytest.raises(ValueError, match="tail_swing"):
        Body("bad", body.links, 0.1, 0.0, (0.0, 0.0, 0.0), setpoints={"tail_swing": 0.1})


@pytest.mark.parametrize("engine", ["mujoco", "pybullet", "dart"])
def test_every_engine_holds_each_growth_joint_at_its_setpoint(arms, engine):
    pytest.importorskip({"mujoco": "mujoco", "pybullet": "pybullet", "dart": "dartpy"}[engine])
    episode = EpisodeConfig(control_steps=5)
    sim = get_registry().build("simulator", engine, {}, prefix="sim", episode=episode)
    try:
        body = Arms(None).body(1.0)
        traj = sim.trajectory(body, np.zeros((episode.control_steps, body.n_controls)))
    finally:
        sim.close()
    at = {name: traj.positions[:, i] for i, name in enumerate(traj.link_names)}
    for side, sign in (("left", 1.0), ("right", -1.0)):
        # the arm's centre from the base's, across: half the base, half the arm, the setpoint
        offset = sign * (at[f"{side}_arm"][:, 1] - at["base"][:, 1])
        assert offset == pytest.approx(BASE[1] / 2 + ARM / 2 + REACH[side], abs=0.002), (engine, side)


@pytest.mark.parametrize("engine", ["mujoco", "pybullet"])
def test_an_exported_file_states_each_growth_joints_own_setpoint(arms, engine):
    pytest.importorskip(engine)
    sim = get_registry().build("simulator", engine, {}, prefix="sim", episode=EpisodeConfig(control_steps=5))
    try:
        body = Arms(None).body(1.0)
        text = sim.export(body, {"mujoco": "mjcf", "pybullet": "urdf"}[engine])
    finally:
        sim.close()
    comment = " ".join(text.split())
    assert f"left_slide {REACH['left']!r}, right_slide {REACH['right']!r}" in comment
