"""Real tiny sweeps (MuJoCo + NEAT) through submitit_local and joblib, analyzed end to end."""
from __future__ import annotations

import csv
from pathlib import Path

import pytest
import yaml

from tests.conftest import run_cli

TINY = ["morph=quadruped", "growth.until=0,2", "seed=0,1", "generations=3", "learner.population=6",
        "progress=false"]


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def sweep_and_analyze(tmp_path: Path, name: str, *launcher: str) -> Path:
    sweep = tmp_path / name
    done = run_cli("-m", *launcher, *TINY, f"hydra.sweep.dir={sweep}", cwd=tmp_path, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    analyzed = run_cli(str(sweep), "--out", str(sweep / "analysis"), cwd=tmp_path, module="morphdev.analyze",
                       timeout=120)
    assert analyzed.returncode == 0, analyzed.stderr[-3000:]
    assert "4 runs" in analyzed.stdout and "(4 complete, 0 incomplete, 0 missing)" in analyzed.stdout
    out = sweep / "analysis"
    stats = {r["setting"]: r for r in read_csv(out / "stats.csv")}
    assert stats["reference"]["n"] == "2" and stats["G=2"]["n"] == "2"
    assert 0.0 <= float(stats["G=2"]["p"]) <= 1.0 and 0.0 <= float(stats["G=2"]["a12"]) <= 1.0
    for stem in ["fig2_quadruped", "fig3_quadruped", "fig4"]:
        assert (out / f"{stem}.png").read_bytes()[:4] == b"\x89PNG" and (out / f"{stem}.svg").exists()
    report = (out / "report.md").read_text()
    assert "4 complete, 0 left out" in report and "| quadruped | G=2 | 2 |" in report
    return sweep


def histories(sweep: Path) -> dict:
    """(until, seed) -> the fitness columns of every generation (wall time differs, of course)."""
    out = {}
    for r in read_csv(sweep / "analysis" / "runs.csv"):
        out.setdefault((r["until"], r["seed"]), []).append((r["generation"], r["best"], r["median"], r["stage"]))
    return out


@pytest.mark.slow
def test_submitit_local_and_joblib_sweeps_agree(tmp_path):
    local = sweep_and_analyze(tmp_path, "local", "hydra/launcher=submitit_local")
    joblib = sweep_and_analyze(tmp_path, "joblib", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2",
                               "evaluator.workers=1")
    # The same seeds give the same runs whichever launcher ran them (MuJoCo repeats bitwise).
    assert histories(local) == histories(joblib)
    assert len(histories(local)) == 4 and all(len(v) == 3 for v in histories(local).values())


@pytest.mark.slow
@pytest.mark.parametrize("preset, jobs, generations", [("paper", 630, 300), ("paper_small", None, None)])
def test_presets_expand_to_their_design(tmp_path, preset, jobs, generations):
    """The preset composes, and its sweep expands (as Hydra's basic sweeper does) to the design."""
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra
    from omegaconf import OmegaConf

    from morphdev_plugins.analysis.runs import _expected_jobs

    GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module="morphdev_conf", version_base="1.3"):
            cfg = compose(config_name="config", overrides=[f"+experiment={preset}"], return_hydra_config=True)
    finally:
        GlobalHydra.instance().clear()
    assert str(cfg.hydra.mode) in ("MULTIRUN", "RunMode.MULTIRUN")
    assert cfg.evaluator.workers == 1  # one core per job: parallel jobs never oversubscribe
    (tmp_path / "multirun.yaml").write_text(OmegaConf.to_yaml(cfg))
    design = _expected_jobs(tmp_path)
    if preset == "paper":
        assert len(design) == jobs and {d[1]["generations"] for d in design} == {generations}
        cells = {(d[1]["morph"], d[1]["until"]) for d in design}
        assert cells == {(m, u) for m in ("quadruped", "hexapod", "octopod") for u in (0, 20, 40, 60, 80, 100, 120)}
        assert {d[1]["seed"] for d in design} == set(range(30))
    else:
        params = yaml.safe_load(OmegaConf.to_yaml(cfg.hydra.sweeper.params))
        assert len(design) == len(str(params["growth.until"]).split(",")) * 10


@pytest.mark.slow
def test_slurm_launcher_defaults_compose_without_warnings():
    import warnings

    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    GlobalHydra.instance().clear()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # e.g. Hydra's deprecated automatic schema matching
            with initialize_config_module(config_module="morphdev_conf", version_base="1.3"):
                cfg = compose(config_name="config", overrides=["hydra/launcher=slurm", "+experiment=paper"],
                              return_hydra_config=True)
    finally:
        GlobalHydra.instance().clear()
    launcher = cfg.hydra.launcher
    assert launcher._target_.endswith("SlurmLauncher")
    assert launcher.cpus_per_task == cfg.evaluator.workers == 1
    assert launcher.timeout_min == 60 and launcher.max_num_timeout == 3 and launcher.signal_delay_s == 120
