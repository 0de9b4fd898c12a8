"""The example third-party behaviour descriptor (plugins/example-descriptor, distribution
morphdev-stance): installed with pip into a temporary target put on PYTHONPATH, as a user
installs a plugin; morphdev finds the descriptor, its schema and option, and a MAP-Elites
run with it fills an archive over stance and step rate from the engine's contacts."""
from __future__ import annotations

import csv

import numpy as np
import pytest

from tests.conftest import ROOT, install_plugin, run_cli, with_plugin

SOURCE = ROOT / "plugins" / "example-descriptor"
pytestmark = pytest.mark.slow  # pip installs the plugin and starts runs in subprocesses


@pytest.fixture(scope="module")
def stance_path(tmp_path_factory) -> str:
    yield from install_plugin(tmp_path_factory, "example-descriptor")


def test_registered_and_validated(stance_path, tmp_path):
    env = with_plugin(stance_path)
    r = run_cli(cwd=tmp_path, env=env, module="morphdev.plugins")
    assert r.returncode == 0, r.stderr
    rows = {tuple(line.split()[:2]): line.split() for line in r.stdout.splitlines()[1:]}
    assert rows[("descriptor", "stance_rate")][2:] == ["stance", "morphdev-stance"]
    r = run_cli("learner=mapelites", "learner/descriptor=stance_rate", "learner.descriptor.max_rate=0",
                cwd=tmp_path, env=env)
    assert r.returncode == 2 and "learner.descriptor.max_rate=0" in r.stderr and "must be > 0.0" in r.stderr
    r = run_cli("learner=mapelites", "learner/descriptor=stance_rate", "sim=ode", cwd=tmp_path, env=env)
    assert r.returncode == 2 and "sim=ode does not report" in r.stderr  # it reads contacts


@pytest.mark.parametrize("sim", ["mujoco", "pybullet"])
def test_a_run_fills_an_archive_over_stance_and_step_rate(stance_path, tmp_path, sim):
    run_dir = tmp_path / "run"
    r = run_cli("learner=mapelites", "learner/descriptor=stance_rate", "learner.descriptor.max_rate=4",
                "learner.bins=[6,8]", f"sim={sim}", "generations=3", "learner.population=8", "record=false",
                f"hydra.run.dir={run_dir}", cwd=tmp_path, env=with_plugin(stance_path), timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    with np.load(run_dir / "archive.npz", allow_pickle=False) as npz:
        names, upper, descriptors = list(npz["names"]), npz["upper"], npz["descriptors"]
        cells = npz["cell"]
    assert names == ["stance", "step_rate"] and list(upper) == [1.0, 4.0]
    assert len(cells) > 1 and np.all((descriptors >= 0) & (descriptors <= upper))
    assert np.all((descriptors[:, 0] > 0) & (descriptors[:, 0] < 1))  # feet stand some of the time, not all
    assert np.any(descriptors[:, 1] > 0)  # and step
    with open(run_dir / "history.csv") as fh:
        assert int(list(csv.DictReader(fh))[-1]["elites"]) == len(cells)


def test_the_docs_show_the_plugins_code():
    """docs/quality-diversity.md's walk-through is the example's file, byte for byte."""
    doc = (ROOT / "docs" / "quality-diversity.md").read_text()
    block = doc.split("# file: morphdev_stance/descriptor.py\n", 1)[1].split("```", 1)[0]
    assert block == (SOURCE / "morphdev_stance" / "descriptor.py").read_text()
    option = (SOURCE / "morphdev_stance" / "conf" / "learner" / "descriptor" / "stance_rate.yaml").read_text()
    assert f"```yaml\n{option}```" in doc
