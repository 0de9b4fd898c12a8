"""pybullet's build banner ("pybullet build time: ..."), which its C module prints on import,
reaches the console at most once per run, however many workers build a simulator."""
from __future__ import annotations

import pytest

from tests.conftest import run_cli


@pytest.mark.slow
def test_a_pool_of_pybullet_workers_prints_no_banner_per_worker(tmp_path):
    out = run_cli("sim=pybullet", "evaluator=pool", "evaluator.workers=2", "generations=1", "learner.population=4",
                  "record=false", f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    text = out.stdout + out.stderr
    assert text.count("pybullet build time") <= 1, text
    assert "done: 1 generation" in out.stdout


def test_the_quiet_import_gives_the_module(capfd):
    from morphdev_plugins.pybullet.quiet import pybullet_module

    module = pybullet_module()
    assert module.__name__ == "pybullet" and callable(module.connect)
    captured = capfd.readouterr()
    assert "build time" not in captured.out + captured.err
