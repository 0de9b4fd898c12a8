"""``python -m morphdev.replay <run dir> [sim=pybullet] [stage=0.5] [other overrides]``.

Rebuilds the run's best controller from ``best.json`` (plain data, no pickle), re-simulates it
on the run's config (with the given overrides: another engine, another morphology stage),
prints its fitness beside the stored one, and writes a recording ``replay-<sim>.rrd`` in the
run directory. The default stage is the one the controller was scored at, so that with the
run's own engine the fitness equals the stored one.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


from .cli import CONFIG_MODULE, fail
from .config import ConfigError


def compose_run_config(run_dir: Path, overrides: list[str]):
    """The run's composed config with its saved overrides, then ``overrides`` on top."""
    import yaml
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    from .cli import searchpath_override

    saved = run_dir / ".hydra" / "overrides.yaml"
    try:
        previous = yaml.safe_load(saved.read_text()) or []
    except (OSError, ValueError) as err:
        fail(f"{run_dir}: cannot read {saved} ({type(err).__name__}); is it a morphdev run directory?")
    searchpath_override([])  # plugins' config dirs, registered as a Hydra search-path plugin
    GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
            try:
                return compose(config_name="config", overrides=[*previous, *overrides])
            except Exception as err:
                fail(str(err).strip().splitlines()[0])
    finally:
        GlobalHydra.instance().clear()


def replay(run_dir: Path, overrides: list[str], stage: float | None = None, record: bool = True) -> dict:
    """Re-simulate the best controller of ``run_dir``; return fitness, stored fitness, stage, file."""
    from .evaluator import SimulatorSpec
    from .experiment import N_INPUTS, plan
    from .registry import get_registry
    from .rundir import read_json

    try:
        best = read_json(run_dir / "best.json")
    except (OSError, ValueError) as err:
        fail(f"{run_dir}: no readable best.json ({type(err).__name__}); has the run finished a generation?")
    cfg = compose_run_config(run_dir, overrides)
    try:
        p = plan(cfg)
    except ConfigError as err:
        fail(str(err))
    registry = get_registry()
    morphology = registry.entry("morphology", p.names["morph"]).factory(p.configs["morph"])
    stage = float(best["stage"] if stage is None else stage)
    body = morphology.body(stage)
    learner = registry.entry("learner", best["learner"]).factory(
        p.configs["learner"], n_inputs=N_INPUTS, n_outputs=body.n_controls, seed=p.run.seed)
    controller = learner.controller_from(best["controller"])
    spec: SimulatorSpec = p.spec()
    evaluator = registry.build("evaluator", "serial", {}, prefix="evaluator", spec=spec)
    try:
        result = evaluator.evaluate(body, controller)
        path = None
        if record and result.targets is not None:
            rec_cfg = registry.config("recorder", "rerun", {"file": f"replay-{p.names['sim']}.rrd"}, "record")
            recorder = registry.entry("recorder", "rerun").factory(rec_cfg, run_dir=run_dir, names=p.names)
            recorder.episode(0, body, evaluator.local_simulator().trajectory(body, result.targets[0]))
            recorder.close()
            path = recorder.path
    finally:
        evaluator.close()
    return {"fitness": float(result.fitness[0]), "stored": float(best["fitness"]), "stage": stage,
            "sim": p.names["sim"], "unstable": bool(result.unstable[0]), "recording": str(path) if path else None}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m morphdev.replay", description=__doc__.split("\n\n")[1])
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("overrides", nargs="*", help="config overrides, e.g. sim=pybullet; stage=<0..1>")
    parser.add_argument("--no-record", action="store_true", help="do not write a recording")
    args = parser.parse_args(argv)
    if not args.run_dir.is_dir():
        fail(f"{args.run_dir}: no such run directory")
    stage = None
    overrides = []
    for o in args.overrides:
        if o.startswith("stage="):
            try:
                stage = float(o.split("=", 1)[1])
            except ValueError:
                fail(f"{o}: stage must be a number in [0, 1]")
            if not 0.0 <= stage <= 1.0:
                fail(f"{o}: stage must be in [0, 1]")
        else:
            overrides.append(o)
    out = replay(args.run_dir, overrides, stage, record=not args.no_record)
    same = "equal to" if out["fitness"] == out["stored"] else f"differs by {out['fitness'] - out['stored']:+.3g} from"
    print(f"replay on {out['sim']} at stage {out['stage']:.3f}: fitness {out['fitness']:+.6f} "
          f"({same} the stored {out['stored']:+.6f}){' UNSTABLE' if out['unstable'] else ''}")
    if out["recording"]:
        print(f"recording: {out['recording']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
