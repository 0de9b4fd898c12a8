"""``sim.inertia``: how each backend takes moments that break the triangle inequality (the
authors' scenes store such moments): as given, or balanced as MuJoCo's compiler does; ``auto``
is each engine's own way and leaves every earlier run as it was."""
from __future__ import annotations

import numpy as np
import pytest

from morphdev.body import balanced_moments, obeys_triangle
from morphdev.checkpoint import fingerprint
from morphdev.config import ConfigError
from morphdev.plugins import get_registry

ENGINES = [e for e in ("mujoco", "pybullet", "dart", "ode") if e in get_registry().names("simulator")]
AUTO = {"mujoco": "balanced", "pybullet": "given", "dart": "given", "ode": "given"}


def build(engine: str, **config):
    try:
        return get_registry().build("simulator", engine, config, prefix="sim")
    except ImportError as err:  # an engine library that is not installed here
        pytest.skip(f"{engine}: {err}")


def scene_body(legs: int = 4):
    return get_registry().build("morphology", "legged", {"legs": legs, "layout": "scene"}, prefix="morph").body(1.0)


def test_balanced_moments_follow_mujocos_rule():
    assert balanced_moments((1.0, 2.0, 3.0)) == (1.0, 2.0, 3.0)  # a rigid body's: kept
    assert balanced_moments((1.0, 2.0, 6.0)) == (3.0, 3.0, 3.0)  # 1 + 2 < 6: their mean on every axis
    assert not obeys_triangle((0.00025, 0.0005, 0.0075)) and obeys_triangle((1.0, 1.0, 2.0))
    body = scene_body()
    balanced = body.balanced()
    assert balanced.structure_key() != body.structure_key()
    for own, even in zip(body.links, balanced.links):
        assert obeys_triangle(even.principal_inertia())
        assert sum(even.principal_inertia()) == pytest.approx(sum(own.principal_inertia()), rel=1e-15)
    solid = get_registry().build("morphology", "legged", {"legs": 4, "inertia": "box"}, prefix="morph").body(1.0)
    assert solid.balanced() is solid  # solid boxes obey it: nothing to balance


@pytest.mark.parametrize("engine", ENGINES)
def test_each_engine_holds_the_moments_it_is_told(engine):
    body = scene_body()
    given = np.array([link.principal_inertia() for link in body.links])
    balanced = np.array([link.principal_inertia() for link in body.balanced().links])
    assert not np.allclose(given, balanced)  # the scenes' moments break the triangle inequality
    for choice, want in (("auto", AUTO[engine]), ("given", "given"), ("balanced", "balanced")):
        sim = build(engine, inertia=choice)
        try:
            got = sim.model_inertia(body)
        finally:
            sim.close()
        assert np.allclose(got, given if want == "given" else balanced, rtol=1e-12, atol=0), (engine, choice)


@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES)
def test_auto_is_the_engines_way_and_the_other_choice_walks_otherwise(engine):
    """``auto`` steps as the named choice bit for bit (every earlier run's setting), the other
    choice differently: the moments matter to the episode."""
    body = scene_body()
    k = np.arange(30)[:, None]
    targets = 0.6 * np.sin(k + np.arange(body.n_controls)[None, :] * np.pi / 2)
    ends = {}
    for choice in ("auto", "given", "balanced"):
        sim = build(engine, inertia=choice)
        try:
            ends[choice] = sim.simulate_batch(body, targets[None]).front_end
        finally:
            sim.close()
    other = "given" if AUTO[engine] == "balanced" else "balanced"
    assert np.array_equal(ends["auto"], ends[AUTO[engine]])
    assert not np.allclose(ends["auto"], ends[other], atol=1e-4)


def test_mujoco_export_refuses_moments_no_mjcf_can_carry():
    if "mujoco" not in ENGINES:
        pytest.skip("no MuJoCo backend")
    sim = build("mujoco", inertia="given")
    try:
        with pytest.raises(ConfigError, match=r"^sim.inertia=given: .*export with sim.inertia=balanced$"):
            sim.export(scene_body())
        solid = get_registry().build("morphology", "legged", {"legs": 4, "inertia": "box"}, prefix="morph").body(1.0)
        assert "<mujoco" in sim.export(solid)  # moments a rigid body can have: given is balanced
    finally:
        sim.close()


def test_auto_keeps_every_fingerprint():
    """A run made before backends had the key resumes: auto, named or not, is the same run."""
    old = {"sim": {"name": "mujoco", "servo": "vrep"}, "seed": 0}
    assert fingerprint(old) == fingerprint({"sim": {"name": "mujoco", "servo": "vrep", "inertia": "auto"}, "seed": 0})
    assert fingerprint(old) != fingerprint({"sim": {"name": "mujoco", "servo": "vrep", "inertia": "given"}, "seed": 0})


def old_paper_run(tmp_path, episode: dict, sim: dict):
    """A run directory as ``+experiment=paper`` wrote it before the preset had its later keys."""
    import yaml

    run = tmp_path / "run"
    (run / ".hydra").mkdir(parents=True)
    (run / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump(["+experiment=paper", "morph=quadruped"]))
    (run / ".hydra" / "config.yaml").write_text(yaml.safe_dump({"episode": episode, "sim": sim}))
    return run


def test_replay_and_resume_keep_an_earlier_paper_runs_own_episode(tmp_path):
    from morphdev.replay import compose_run_config
    from morphdev.resume import own_preset_values

    run = old_paper_run(tmp_path, {"control_steps": 30}, {"name": "mujoco", "servo": "vrep"})
    cfg = compose_run_config(run, [])
    assert cfg.episode.preroll_steps == 0 and cfg.sim.inertia == "auto"  # the run's own, not the preset's
    assert compose_run_config(run, ["sim.inertia=given"]).sim.inertia == "given"  # unless asked for
    assert own_preset_values(run, ["+experiment=paper"], []) == ["episode.preroll_steps=0", "sim.inertia=auto"]
    assert own_preset_values(run, ["+experiment=paper"], ["episode.preroll_steps=10"]) == ["sim.inertia=auto"]
    assert own_preset_values(run, ["morph=quadruped"], []) == []  # no preset: its overrides compose it
    new = old_paper_run(tmp_path / "new", {"preroll_steps": 10}, {"name": "mujoco", "inertia": "given"})
    assert compose_run_config(new, []).episode.preroll_steps == 10
    assert own_preset_values(new, ["+experiment=paper"], []) == ["episode.preroll_steps=10", "sim.inertia=given"]


@pytest.mark.slow
def test_export_of_the_paper_preset_says_in_one_line_what_to_do(tmp_path):
    from tests.conftest import run_cli

    r = run_cli("+experiment=paper", "--out", str(tmp_path / "q.xml"), cwd=tmp_path, module="morphdev.export")
    assert r.returncode == 2 and not (tmp_path / "q.xml").exists()
    assert r.stderr.strip() == ("morphdev: error: sim.inertia=given: the links' moments break the triangle "
                                "inequality, which MuJoCo's compiler refuses, so no MJCF file can carry them; "
                                "export with sim.inertia=balanced")
    r = run_cli("+experiment=paper", "sim.inertia=balanced", "--out", str(tmp_path / "q.xml"), cwd=tmp_path,
                module="morphdev.export")
    assert r.returncode == 0 and (tmp_path / "q.xml").exists()
