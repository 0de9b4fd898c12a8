"""Which parts a replay uses: the run's own recorder (its file suffix, a name of the replay's
own, none with record=false) and the run's own evaluator."""
from omegaconf import OmegaConf

from morphdev.experiment import plan
from morphdev.replay import replay_recorder_config

CFG = {
    "generations": 2, "seed": 0, "progress": False,
    "record": {"name": "rerun", "every": 3, "file": "curves.rrd"},
    "sim": {"name": "mujoco"}, "morph": {"name": "legged"}, "growth": {"name": "linear", "until": 2},
    "learner": {"name": "neat", "population": 6}, "evaluator": {"name": "serial"},
}


def test_the_replay_records_with_the_runs_recorder_into_a_file_of_its_own(tmp_path):
    (tmp_path / "replay-mujoco.rrd").write_text("an earlier replay")
    config, path = replay_recorder_config(plan(OmegaConf.create(CFG)), tmp_path, None, [])
    assert path == tmp_path / "replay-mujoco-2.rrd"
    assert (config.file, config.every) == ("replay-mujoco-2.rrd", 3)  # the run's settings but the file


def test_a_run_without_a_recorder_replays_without_a_recording(tmp_path):
    assert replay_recorder_config(plan(OmegaConf.create({**CFG, "record": False})), tmp_path, 0.5, []) == (None, None)
