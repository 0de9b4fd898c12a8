"""``python -m morphdev [overrides]``: compose the Hydra config, validate it, run.

Examples::

    python -m morphdev                                   # the paper's default run
    python -m morphdev sim=pybullet morph=octopod growth.until=100
    python -m morphdev -m morph=quadruped,hexapod growth.until=0,20 'seed=range(3)'
"""
from __future__ import annotations

import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from .cli import (CONFIG_MODULE, EXIT_BUSY, exit_code, fail, precheck, resume_overrides, searchpath_override,
                  Stopped, stop_on_signals, stop_reason)
from .config import ConfigError


@hydra.main(version_base="1.3", config_path=f"pkg://{CONFIG_MODULE}", config_name="config")
def hydra_app(cfg: DictConfig) -> float:
    """One run (or one job of a sweep) in Hydra's output directory."""
    from hydra.core.hydra_config import HydraConfig

    from .cores import cap_workers, concurrent_jobs
    from .experiment import plan, run_experiment
    from .rundir import RunDirBusy

    try:
        p = plan(cfg)
    except ConfigError as err:
        fail(str(err))
    cap_workers(p.configs["evaluator"], concurrent_jobs(HydraConfig.get()),
                population=getattr(p.configs["learner"], "population", None))
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    try:
        choices = {k: v for k, v in HydraConfig.get().runtime.choices.items() if not k.startswith("hydra")}
        summary = run_experiment(p, run_dir, OmegaConf.to_container(cfg, resolve=True), options=choices)
    except ConfigError as err:
        fail(str(err))
    except RunDirBusy as err:
        fail(str(err), EXIT_BUSY)
    if p.run.progress:
        print(f"done: best of the last generation {summary['final_best']:+.4f} (best ever {summary['best_ever']:+.4f}), "
              f"results in {run_dir}", flush=True)
    return summary["final_best"]


def main() -> None:
    """The command line: resume= and plugin search path, the precheck, then Hydra."""
    stop_on_signals()
    try:
        argv = resume_overrides(sys.argv[1:])
        argv = searchpath_override(argv)
        precheck(argv)
        sys.argv = [sys.argv[0], *argv]
        hydra_app()
    except KeyboardInterrupt as stop:
        # Outside the generation loop (which reports what it saved): no generation was cut short.
        lead = "" if isinstance(stop, Stopped) else "\n"  # after the terminal's ^C
        print(f"{lead}morphdev: {stop_reason(stop)}; run the same command again to start or resume the run",
              file=sys.stderr, flush=True)
        raise SystemExit(exit_code(stop)) from None


if __name__ == "__main__":
    main()
