"""``+experiment=paper``: the authors' setup as four choices, each undone by one override."""
import subprocess
import sys

import pytest
from hydra import compose, initialize_config_module


def composed(*overrides):
    with initialize_config_module(config_module="morphdev_conf", version_base=None):
        return compose("config", overrides=["+experiment=paper", *overrides], return_hydra_config=True)


def test_the_four_choices_of_the_authors_setup():
    cfg = composed()
    assert cfg.morph.layout == "scene"
    assert cfg.sim.servo == "vrep"
    assert cfg.learner.name == "multineat"
    assert cfg.episode.fitness == "head_x"
    assert cfg.episode.preroll_steps == 10  # 50 ms at zero targets first, as the authors' episode
    assert cfg.sim.inertia == "given"  # the scenes' moments as ODE steps them, on MuJoCo too
    assert cfg.generations == 300 and cfg.learner.population == 50
    params = cfg.hydra.sweeper.params
    assert params["growth.until"] == "0,20,40,60,80,100,120" and params.seed == "range(30)"


@pytest.mark.slow
@pytest.mark.parametrize("override,key,value", [
    ("learner=neat", "learner.name", "neat"),
    ("sim.servo=pd", "sim.servo", "pd"),
    ("morph.layout=compact", "morph.layout", "compact"),
    ("episode.fitness=forward", "episode.fitness", "forward"),
    ("episode.preroll_steps=0", "episode.preroll_steps", 0),
    ("sim.inertia=auto", "sim.inertia", "auto"),
    ("sim=ode", "sim.inertia", "given"),
    ("sim=pybullet", "sim.servo", "vrep"),
    ("sim=dart", "sim.servo", "vrep"),
])
def test_each_choice_is_one_override_away(override, key, value):
    cfg = composed(override)
    node = cfg
    for part in key.split("."):
        node = node[part]
    assert node == value


def test_the_development_study_keeps_its_committed_episode():
    """It shares the preset's setup but ran without the preroll: its results stay reproducible."""
    with initialize_config_module(config_module="morphdev_conf", version_base=None):
        cfg = compose("config", overrides=["+experiment=development_study"], return_hydra_config=True)
    assert cfg.episode.preroll_steps == 0 and cfg.sim.inertia == "auto"
    assert cfg.sim.servo == "vrep" and cfg.learner.name == "multineat" and cfg.morph.layout == "scene"


@pytest.mark.slow
def test_cfg_job_shows_the_choices():
    out = subprocess.run([sys.executable, "-m", "morphdev", "+experiment=paper", "--cfg", "job"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    for line in ("servo: vrep", "layout: scene", "name: multineat", "fitness: head_x"):
        assert line in out.stdout
