"""A full disk (ENOSPC) during a write stops the run with one line; the last saved generation's
files stay intact, and the same command finishes the run once there is room.

The error is the kernel's own: the write's temp file is made a symlink to /dev/full, where
every write fails with ENOSPC. Removing the failed temp file is what makes room again.
"""
import json
import os
from pathlib import Path

import pytest

from tests.conftest import run_cli
from tests.reliability.test_resume import history

pytestmark = [pytest.mark.slow, pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (Linux)")]  # each test here starts the CLI or a real run
ARGS = ["learner.population=4", "seed=8", "record=false"]


def one_line(out) -> str:
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    return lines[0]


@pytest.mark.parametrize("tmp_name", ["checkpoint.json.tmp", "history.csv.tmp"])
def test_disk_full_while_resuming_keeps_the_saved_generation(tmp_path, tmp_name):
    straight = tmp_path / "straight"
    assert run_cli(*ARGS, "generations=5", f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    run = tmp_path / "run"
    assert run_cli(*ARGS, "generations=3", f"hydra.run.dir={run}", cwd=tmp_path).returncode == 0
    saved = {name: (run / name).read_bytes() for name in ("checkpoint.json", "history.csv")}
    os.symlink("/dev/full", run / tmp_name)
    out = run_cli(*ARGS, "generations=5", f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 74, out.stderr
    line = one_line(out)
    target = tmp_name.removesuffix(".tmp")
    assert line.startswith(f"morphdev: error: cannot write {run / target}: No space left on device;"), line
    assert "generations up to 2 are saved" in line and "run the same command again" in line
    assert {name: (run / name).read_bytes() for name in saved} == saved  # history.csv too: no row of generation 3
    json.loads((run / "best.json").read_text())
    assert not (run / tmp_name).exists() and not (run / tmp_name).is_symlink()
    again = run_cli(*ARGS, "generations=5", f"hydra.run.dir={run}", cwd=tmp_path)
    assert again.returncode == 0 and "resuming" in again.stdout, again.stderr
    assert history(run) == history(straight)
    assert (run / "best.json").read_text() == (straight / "best.json").read_text()


def test_disk_full_in_the_first_generation_says_nothing_is_saved_yet(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    os.symlink("/dev/full", run / "best.json.tmp")
    out = run_cli(*ARGS, "generations=2", f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 74, out.stderr
    line = one_line(out)
    assert f"cannot write {run / 'best.json'}: No space left on device" in line and "nothing saved yet" in line
    assert not (run / "checkpoint.json").exists() and not (run / "best.json").exists()
