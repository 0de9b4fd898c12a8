"""A pool worker killed mid-run: the evaluator restarts it, the run's results do not change."""
import signal
import time

import psutil
import pytest

from tests.conftest import run_cli
from tests.reliability.test_resume import history, start, wait_for_generation

pytestmark = pytest.mark.slow  # each test here starts the CLI or a real run

ARGS = ["evaluator=pool", "evaluator.workers=2", "generations=6", "learner.population=8", "seed=4", "record=false"]


def test_run_survives_a_killed_worker_with_identical_results(tmp_path):
    straight = tmp_path / "straight"
    assert run_cli(*ARGS, f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    run = tmp_path / "run"
    proc = start([*ARGS, f"hydra.run.dir={run}"], tmp_path)
    wait_for_generation(proc, 1)
    workers = [c for c in psutil.Process(proc.pid).children(recursive=True) if "spawn_main" in " ".join(c.cmdline())]
    assert workers, "the pool evaluator started no worker process"
    workers[0].send_signal(signal.SIGKILL)
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err[-2000:]
    assert "restarting it" in err  # the user is told
    assert history(run) == history(straight)
    time.sleep(0.5)
    assert not [p for p in psutil.process_iter(["cmdline"]) if str(run) in " ".join(p.info["cmdline"] or [])]


def test_a_worker_killed_every_few_generations_never_hangs_the_run(tmp_path):
    args = [*ARGS[:2], "generations=12", *ARGS[3:]]
    straight = tmp_path / "straight"
    assert run_cli(*args, f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    run = tmp_path / "run"
    proc = start([*args, f"hydra.run.dir={run}"], tmp_path)
    for k, victim in ((1, 0), (4, 1), (7, 0), (10, 1)):
        wait_for_generation(proc, k)
        workers = sorted((c for c in psutil.Process(proc.pid).children(recursive=True)
                          if "spawn_main" in " ".join(c.cmdline())), key=lambda c: c.create_time())
        workers[victim % len(workers)].send_signal(signal.SIGKILL)
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err[-2000:]
    assert err.count("restarting it") == 4
    assert history(run) == history(straight)


def _die_by(signum: int, conn) -> None:
    """A worker that dies of ``signum`` before it answers, as one still starting does."""
    import os

    signal.signal(signum, signal.SIG_DFL)
    os.kill(os.getpid(), signum)


@pytest.mark.parametrize("signum,stop", [(signal.SIGINT, KeyboardInterrupt), (signal.SIGTERM, "Stopped")])
def test_a_worker_killed_by_a_stop_signal_while_starting_stops_the_run(signum, stop):
    """Ctrl-C or SIGTERM to the process group can kill a worker before it has a handler: the
    run stops as that signal says (exit 130 / 143, what is saved is kept), not as a failed worker."""
    from morphdev.evaluator import SimulatorSpec
    from morphdev.exits import Stopped
    from morphdev.plugins import get_registry
    from morphdev_plugins.evaluators.slices import WorkerFailed

    evaluator = get_registry().build("evaluator", "pool", {"workers": 1}, spec=SimulatorSpec("mujoco", {}, {}))
    ctx = evaluator._ctx
    parent, child = ctx.Pipe()
    process = ctx.Process(target=_die_by, args=(signum, child))
    process.start()
    child.close()  # as the pool does: the worker holds the only other end
    expected = KeyboardInterrupt if stop is KeyboardInterrupt else Stopped
    with pytest.raises(expected) as caught:
        evaluator._await_ready({0: (process, parent)})
    assert not isinstance(caught.value, WorkerFailed)
    assert getattr(caught.value, "signum", signal.SIGINT) == signum
    evaluator.close()
