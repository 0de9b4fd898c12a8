"""Workers beyond the cores or the population are capped, with one line, before anything starts."""
import time
from types import SimpleNamespace

import pytest

import morphdev.cores
from morphdev.cores import available_cores, cap_workers
from tests.reliability.test_resume import start
from tests.reliability.test_signals import pool_workers


@pytest.mark.slow
def test_a_thousand_workers_on_this_machine_start_at_most_its_cores(tmp_path):
    proc = start(["evaluator=pool", "evaluator.workers=1000", "learner.population=6", "generations=3",
                  "record=false", f"hydra.run.dir={tmp_path / 'run'}"], tmp_path)
    most = 0
    while proc.poll() is None:
        most = max(most, len(pool_workers(proc.pid)))
        time.sleep(0.02)
    _, err = proc.communicate()
    assert proc.returncode == 0, err
    cores = available_cores()
    assert 0 < most <= cores
    assert err.splitlines() == [f"morphdev: evaluator.workers=1000 lowered to {cores}: this process may run on "
                                f"{cores} cores; more only add processes and memory, results are the same"]


def test_the_population_bounds_the_workers_too(monkeypatch, capsys):
    monkeypatch.setattr(morphdev.cores, "available_cores", lambda: 64)  # a big node
    asked = SimpleNamespace(workers=1000)
    cap_workers(asked, population=10)
    assert asked.workers == 10
    assert capsys.readouterr().err == ("morphdev: evaluator.workers=1000 lowered to 10: "
                                       "a population of 10 keeps at most 10 busy\n")
    everything = SimpleNamespace(workers=0)  # "all cores": 10 of the 64 are enough, silently
    cap_workers(everything, population=10)
    assert everything.workers == 10 and capsys.readouterr().err == ""
    cluster = SimpleNamespace(workers=200, address="auto")  # Ray actors elsewhere: not this node's cores
    cap_workers(cluster, population=100)
    assert cluster.workers == 100 and "lowered to 100" in capsys.readouterr().err
    fits = SimpleNamespace(workers=8)
    cap_workers(fits, population=10)
    assert fits.workers == 8 and capsys.readouterr().err == ""


@pytest.mark.slow
def test_the_pool_starts_no_worker_without_episodes():
    """Through the API (no CLI cap): a population of 2 on workers=3 starts 2 processes."""
    from tests.test_evaluators import RandomCandidates, body, evaluator

    pool = evaluator("pool", "mujoco", workers=3)
    try:
        b = body()
        result = pool.evaluate(b, RandomCandidates(2, b.n_controls, seed=1))
        assert len(result.fitness) == 2
        assert [pid is not None for pid in pool.worker_pids()] == [True, True, False]
    finally:
        pool.close()
