"""Sweep jobs x evaluator workers never exceed the cores given to the process."""
from dataclasses import dataclass
from types import SimpleNamespace

from hydra.types import RunMode

from morphdev.cores import available_cores, cap_workers, concurrent_jobs


@dataclass
class Evaluator:
    workers: int


def hydra(mode, target, **launcher):
    return SimpleNamespace(mode=mode, launcher={"_target_": target, **launcher})


JOBLIB = "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"


def test_single_run_and_slurm_keep_every_core():
    assert concurrent_jobs(hydra(RunMode.RUN, JOBLIB)) == 1
    assert concurrent_jobs(hydra(RunMode.MULTIRUN, "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher")) == 1
    ev = Evaluator(0)
    cap_workers(ev, 1)
    assert ev.workers == 0  # the evaluator resolves 0 to all cores itself


def test_joblib_jobs_share_the_cores():
    cores = available_cores()
    assert concurrent_jobs(hydra(RunMode.MULTIRUN, JOBLIB, n_jobs=-1)) == cores
    assert concurrent_jobs(hydra(RunMode.MULTIRUN, JOBLIB, n_jobs=1)) == 1
    ev = Evaluator(0)
    cap_workers(ev, 2)
    assert ev.workers == max(1, cores // 2)
    ev = Evaluator(64)
    cap_workers(ev, 2)
    assert ev.workers == max(1, cores // 2)
    ev = Evaluator(1)
    cap_workers(ev, 2)
    assert ev.workers == 1
