"""The example third-party development (plugins/example-development, distribution
morphdev-onset): installed with pip into a temporary target put on PYTHONPATH, as a user
installs a plugin; morphdev finds the development, its schema and option, and a run with
it evolves each genome's onset and moves the legs within every episode."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from tests.conftest import ROOT, install_plugin, run_cli, with_plugin

SOURCE = ROOT / "plugins" / "example-development"
pytestmark = pytest.mark.slow  # pip installs the plugin and starts runs in subprocesses


@pytest.fixture(scope="module")
def onset_path(tmp_path_factory) -> str:
    yield from install_plugin(tmp_path_factory, "example-development")


def test_registered_and_validated(onset_path, tmp_path):
    env = with_plugin(onset_path)
    r = run_cli(cwd=tmp_path, env=env, module="morphdev.plugins")
    assert r.returncode == 0, r.stderr
    rows = {tuple(line.split()[:2]): line.split() for line in r.stdout.splitlines()[1:]}
    assert rows[("development", "sigmoid_onset")][2:] == ["onset", "morphdev-onset"]
    r = run_cli("development=sigmoid_onset", "development.width=0", cwd=tmp_path, env=env)
    assert r.returncode == 2 and "development.width=0" in r.stderr and "must be > 0.0" in r.stderr
    r = run_cli("development=sigmoid_onset", "development.start=1.0", cwd=tmp_path, env=env)
    assert r.returncode == 2 and "nothing would develop" in r.stderr


@pytest.mark.parametrize("learner", ["cmaes", "neat"])
def test_a_run_evolves_the_onset(onset_path, tmp_path, learner):
    run_dir = tmp_path / "run"
    r = run_cli("development=sigmoid_onset", "growth=constant", f"learner={learner}", "generations=4",
                "learner.population=8", "record=false", f"hydra.run.dir={run_dir}", cwd=tmp_path,
                env=with_plugin(onset_path), timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    with open(run_dir / "history.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 4
    onsets = np.array([[float(row[f"dev_onset_s_{s}"]) for s in ("q25", "median", "q75")] for row in rows])
    assert np.all((onsets >= 0.0) & (onsets <= 3.0))  # seconds within the 3 s episode
    assert np.all(onsets[:, 0] <= onsets[:, 2]) and len({tuple(o) for o in onsets}) > 1  # a spread, and it moves
    best = json.loads((run_dir / "best.json").read_text())
    individual = best["development"]["individual"]
    assert best["development"]["option"] == "sigmoid_onset"
    assert individual["onset_s"] == pytest.approx(3.0 * individual["genes"]["onset"])
    assert best["controller"]["development_genes"] == [individual["genes"]["onset"]]


def test_the_docs_show_the_plugins_code():
    """docs/development.md's walk-through is the example's file, byte for byte."""
    doc = (ROOT / "docs" / "development.md").read_text()
    block = doc.split("# file: morphdev_onset/development.py\n", 1)[1].split("```", 1)[0]
    assert block == (SOURCE / "morphdev_onset" / "development.py").read_text()
