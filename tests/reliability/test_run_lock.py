"""One writer per run directory: a second run or sweep job there is refused; kill -9 frees it."""
import json
import signal

import pytest

from tests.conftest import run_cli
from tests.reliability.test_resume import start, wait_for_generation

pytestmark = pytest.mark.slow  # each test here starts the CLI or a real run

ARGS = ["generations=400", "learner.population=6", "seed=2", "record=false"]


def files(run):
    return {p.relative_to(run): p.read_bytes() for p in sorted(run.rglob("*")) if p.is_file()}


def generations(run):
    return [int(line.split(",")[0]) for line in (run / "history.csv").read_text().splitlines()[1:]]


def test_second_writer_is_refused_and_a_killed_holder_frees_the_directory(tmp_path):
    run = tmp_path / "run"
    first = start([*ARGS, f"hydra.run.dir={run}"], tmp_path)
    try:
        wait_for_generation(first, 2)
        hydra_files = files(run / ".hydra")
        again = run_cli(*ARGS, f"hydra.run.dir={run}", cwd=tmp_path, timeout=120)
        assert again.returncode == 75, again.stderr
        lines = again.stderr.strip().splitlines()
        assert len(lines) == 1 and f"pid {first.pid} on " in lines[0] and "in use" in lines[0], again.stderr
        assert str(run) in lines[0] and "Traceback" not in again.stderr
        assert files(run / ".hydra") == hydra_files  # refused before Hydra wrote anything there
        # A sweep job into the same directory (hydra.sweep.subdir) is refused the same way.
        sweep = run_cli("-m", *ARGS, f"hydra.sweep.dir={tmp_path}", "hydra.sweep.subdir=run", cwd=tmp_path, timeout=120)
        assert sweep.returncode == 75 and f"pid {first.pid} on " in sweep.stderr, sweep.stderr[-2000:]
        assert first.poll() is None  # the holder ran on, untouched
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait(timeout=30)
    assert (run / ".morphdev.lock").read_text().split()[0] == str(first.pid)  # stale, but the kernel let go
    saved = json.loads((run / "checkpoint.json").read_text())["generation"]
    assert generations(run)[:saved + 1] == list(range(saved + 1))
    out = run_cli(*ARGS, f"generations={saved + 3}", f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 0 and "resuming" in out.stdout, out.stderr
    assert generations(run) == list(range(saved + 3))
