"""Replay's notes on why a fitness differs from the stored one."""
from morphdev.replay import explain

BASE = {"fitness": 1.0, "stored": 1.2, "stage": 1.0, "stored_stage": 1.0, "sim": "pybullet",
        "stored_sim": "mujoco", "closed_loop": False}


def test_no_note_when_the_fitness_is_the_stored_one():
    assert explain({**BASE, "fitness": 1.2}) == []


def test_another_engine_names_the_controller_kind():
    (open_note,) = explain(BASE)
    assert "open-loop" in open_note and "senses nothing" in open_note
    (closed_note,) = explain({**BASE, "closed_loop": True})
    assert "closed-loop" in closed_note and "senses nothing" not in closed_note
    assert "pybullet" in closed_note and "mujoco" in closed_note


def test_another_stage_is_another_body():
    notes = explain({**BASE, "sim": "mujoco", "stage": 0.5})
    assert len(notes) == 1 and "stage 1.000" in notes[0] and "stage 0.500" in notes[0]
