"""``python -m morphdev.replay <run dir> [sim=pybullet] [stage=0.5] [other overrides]``
or ``python -m morphdev.replay --targets FILE.csv [morph=hexapod] [sim=dart] [stage=1]``.

Rebuilds the run's best controller from ``best.json`` (plain data, no pickle), re-simulates it
on the run's config (with the given overrides: another engine, another morphology stage) in
its own development (a lifetime development's growth within the episode, an evolved
development's genes: the best individual's own),
prints its fitness beside the stored one, and writes a recording in the run directory with the
run's own recorder (its ``record`` option; none with ``record=false``), named after the replay
(``replay-<sim>[_stage<x>][_<overrides>]`` and the suffix of the run's recording, ``.rrd``;
``-2``, ``-3`` ... where that name is taken, so no replay overwrites another's). The episode
runs on the run's own evaluator, which gives serial's fitness (docs/evaluators.md);
``evaluator=serial`` spares starting workers for one episode. The default stage is the one the
controller was scored at, so that with the run's own engine the fitness equals the stored
one; on another engine it differs, because the controller is open loop (below).

With ``--targets`` it runs a given gait instead: a CSV of joint targets (radians), a header
row naming the control columns (docs/morphology.md lists them in order: ``leg0l_swing``,
``leg0l_lift``, ...; any column order) and one row per control step, on the default config
with the given overrides (default stage 1, the grown body), and prints its fitness.
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path


from .exits import fail
from .precheck import CONFIG_MODULE
from .config import ConfigError


def compose_run_config(run_dir: Path, overrides: list[str]):
    """The run's composed config with its saved overrides, then ``overrides`` on top.

    A key a preset set after the run was made (``checkpoint.EARLIER_VALUES``) keeps the run's
    own value, unless ``overrides`` set it: the replay is the run's episode.
    """
    import yaml
    from omegaconf import OmegaConf

    from .checkpoint import own_values

    saved = run_dir / ".hydra" / "overrides.yaml"
    try:
        previous = yaml.safe_load(saved.read_text()) or []
    except (OSError, ValueError) as err:
        fail(f"{run_dir}: cannot read {saved} ({type(err).__name__}); is it a morphdev run directory?")
    cfg = compose_config([*previous, *overrides])
    given = {o.lstrip("+~").split("=", 1)[0] for o in overrides}
    pins = [f"{k}={v}" for k, v in own_values(run_dir).items()
            if k not in given and OmegaConf.select(cfg, k) is not None and OmegaConf.select(cfg, k) != v]
    return compose_config([*previous, *pins, *overrides]) if pins else cfg


def compose_config(overrides: list[str]):
    """morphdev's primary config composed with ``overrides`` (plugins' config dirs included)."""
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    from .plugins import use_plugin_configs

    from hydra.core.override_parser.overrides_parser import OverridesParser

    from .precheck import composition_error

    use_plugin_configs()  # plugins' config dirs, registered as a Hydra search-path plugin
    GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
            try:
                parsed = OverridesParser.create().parse_overrides(overrides)
            except Exception as err:
                fail(f"bad override: {str(err).strip().splitlines()[0]}")
            try:
                return compose(config_name="config", overrides=overrides)
            except Exception as err:
                # The main command's one line: an unknown option lists the group's options, a
                # misspelt key names its closest match.
                loader = GlobalHydra.instance().config_loader()
                fail(composition_error(err, compose, parsed, loader))
    finally:
        GlobalHydra.instance().clear()


# Why the fitness changes with the engine, for the replay's output: the controller's inputs are
# a sine and a bias (experiment.N_INPUTS), so it plays the same joint targets whatever happens.
OPEN_LOOP = ("open-loop gaits do not transfer exactly between engines: the controller senses nothing "
             "(its inputs are a sine and a bias), so {sim} gets the joint targets that {stored} scored, "
             "and {sim}'s servos and contacts make another gait of them, which walks another distance "
             "(docs/backends.md, \"Cross-engine gap\", measures it). Compare fitness within one engine.")
CLOSED_LOOP = ("closed-loop gaits do not transfer exactly between engines either: the controller senses "
               "the joint positions, and {sim}'s servos and contacts put the joints elsewhere than {stored}'s "
               "did, so it sees other inputs and walks another gait. Compare fitness within one engine.")


def recording_path(run_dir: Path, sim: str, stage: float | None, overrides: list[str], suffix: str = ".rrd") -> Path:
    """A file of its own for this replay: ``replay-<sim>[_stage<x>][_<overrides>]<suffix>`` in
    ``run_dir``, with ``-2``, ``-3`` ... appended while that name is taken."""
    parts = [sim] + ([f"stage{stage:g}"] if stage is not None else [])
    # the overrides as a readable file name: sim.servo=pd -> sim.servo-pd (sim= is already first)
    parts += [re.sub(r"[^A-Za-z0-9._-]+", "-", o) for o in overrides if not o.startswith("sim=")]
    stem = "replay-" + "_".join(parts)[:80]
    path, k = run_dir / f"{stem}{suffix}", 1
    while path.exists():
        k += 1
        path = run_dir / f"{stem}-{k}{suffix}"
    return path


def replay_recorder_config(p, run_dir: Path, stage: float | None, overrides: list[str]):
    """The run's recorder config (``record``) writing a file of the replay's own, and that
    file; (None, None) when the run records nothing, or its recorder's config has no ``file``
    to name (it would write over the run's own recording)."""
    import dataclasses

    config = p.configs.get("record")
    if "record" not in p.names or not dataclasses.is_dataclass(config) or not hasattr(config, "file"):
        return None, None
    path = recording_path(run_dir, p.names["sim"], stage, overrides, Path(config.file).suffix)
    return dataclasses.replace(config, file=path.name), path


class FixedStage:
    """A growth schedule at one stage for every generation: the stage a replay asks for."""

    def __init__(self, stage: float):
        self._stage = float(stage)

    def stage(self, generation: int) -> float:
        return self._stage

    def ends_at(self) -> int:
        return 0


def replay(run_dir: Path, overrides: list[str], stage: float | None = None, record: bool = True,
           cell: str | None = None, capture: bool = False) -> dict:
    """Re-simulate the best controller of ``run_dir`` (``cell``: the elite of that cell of a
    quality-diversity learner's archive, :meth:`~morphdev.learner.Learner.elite`); return
    fitness, stored fitness, stage, file; ``capture``: also the episode's body and trajectory
    (``episode``), whether or not the run records (to draw it)."""
    from .evaluator import SimulatorSpec
    from .experiment import build_development, build_learner, development_genes, plan
    from .learner import is_closed_loop
    from .plugins import get_registry
    from .rundir import read_json

    if cell is None:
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
    if cell is not None:
        try:
            best = registry.entry("learner", p.names["learner"]).factory.elite(run_dir, cell)
        except (ConfigError, ValueError) as err:
            fail(str(err))
        except AttributeError:
            fail(f"learner={p.names['learner']} keeps no archive of elites; replay its best without --cell")
        try:  # the engine the run scored its elites on, as best.json names it
            best["sim"] = read_json(run_dir / "best.json").get("sim")
        except (OSError, ValueError):
            best["sim"] = None
    morphology = registry.entry("morphology", p.names["morph"]).factory(p.configs["morph"])
    named = overrides if cell is None else [f"cell{best['cell']}", *overrides]  # the recording's name
    rec_cfg, path = replay_recorder_config(p, run_dir, stage, named) if record else (None, None)
    stage = float(best["stage"] if stage is None else stage)
    try:
        development = build_development(p, morphology, FixedStage(stage))
        learner = build_learner(p, morphology.body(stage).n_controls, len(development.genes))
    except ConfigError as err:
        fail(str(err))
    controller = type(learner).controller_from(best["controller"])
    # The best individual's own body over its lifetime, its schedule's stage fixed at ``stage``.
    lives = development.lifetimes(int(best.get("generation") or 0), 1, development_genes(development, controller))
    body, growth = lives.individual(0)
    spec: SimulatorSpec = p.spec()
    evaluator = registry.entry("evaluator", p.names["evaluator"]).factory(p.configs["evaluator"], spec=spec)
    episode = None
    try:
        result = evaluator.evaluate(lives.body, controller, growth=lives.growth)
        if (path is not None or capture) and result.targets is not None:
            sim = evaluator.local_simulator()
            trajectory = (sim.trajectory(body, result.targets[0]) if growth is None
                          else sim.trajectory(lives.body, result.targets[0], growth=growth))
            episode = (body, trajectory)
            if path is not None:
                recorder = registry.entry("recorder", p.names["record"]).factory(rec_cfg, run_dir=run_dir,
                                                                                 names=p.names)
                recorder.episode(0, body, trajectory)
                recorder.close()
        else:
            path = None
    finally:
        evaluator.close()
    raw = result.raw
    forward = float(raw.front_end[0, 0] - raw.front_start[0, 0]) if raw is not None else float("nan")
    return {"fitness": float(result.fitness[0]), "stored": float(best["fitness"]), "stage": stage, "forward": forward,
            "generation": best.get("generation"),
            "stored_stage": float(best["stage"]), "sim": p.names["sim"], "stored_sim": best.get("sim"),
            "unstable": bool(result.unstable[0]), "recording": str(path) if path else None,
            "closed_loop": is_closed_loop(p.configs["learner"]), "cell": best.get("cell"),
            "descriptors": best.get("descriptors"), "episode": episode}


def explain(out: dict) -> list[str]:
    """Notes on why a replay's fitness differs from the stored one (none when it is equal)."""
    if out["fitness"] == out["stored"]:
        return []
    notes = []
    if out["stored_sim"] and out["sim"] != out["stored_sim"]:
        why = CLOSED_LOOP if out.get("closed_loop") else OPEN_LOOP
        notes.append("note: " + why.format(sim=out["sim"], stored=out["stored_sim"]))
    if out["stage"] != out["stored_stage"]:
        notes.append(f"note: the controller was scored at stage {out['stored_stage']:.3f}; at stage "
                     f"{out['stage']:.3f} it drives another body")
    return notes


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m morphdev.replay", description=__doc__.split("\n\n")[1])
    parser.add_argument("args", nargs="*", metavar="[run_dir] overrides",
                        help="a run directory (unless --targets), then config overrides, e.g. sim=pybullet; stage=<0..1>")
    parser.add_argument("--targets", type=Path, metavar="FILE.csv",
                        help="run this joint-target sequence (header row of control names, a row per control step)")
    parser.add_argument("--cell", metavar="CELL",
                        help="replay the elite of this cell of a MAP-Elites archive (archive.npz): its index, one "
                             "index per descriptor (2,0,4,1; a grid archive) or best")
    parser.add_argument("--no-record", action="store_true", help="do not write a recording")
    parser.add_argument("--video", type=Path, metavar="FILE",
                        help="also draw the replayed episode into FILE (.gif, .png filmstrip, .mp4), as python -m "
                             "morphdev.render draws a recording; also for a run made with record=false")
    args = parser.parse_args(argv)
    if args.cell is not None and args.targets is not None:
        parser.error("--cell replays an elite of a run's archive: not with --targets")
    if args.video is not None:
        from .render import check_out

        check_out(args.video)  # refused before any work
    rest = list(args.args)
    if args.targets is None:
        if not rest:
            parser.error("give a run directory, or --targets FILE.csv")
        run_dir = Path(rest.pop(0))
        if not run_dir.is_dir():
            fail(f"{run_dir}: no such run directory")
        from .rundir import sweep_instead_of_run

        sweep = sweep_instead_of_run(run_dir)
        if sweep:
            fail(sweep)
    stage, overrides = _stage_and_overrides(rest)
    if args.targets is not None:
        from .replay_targets import replay_targets

        out = replay_targets(args.targets, overrides, 1.0 if stage is None else stage, capture=args.video is not None)
        print(f"{args.targets} on {out['sim']}, {out['morph']} at stage {out['stage']:.3f}: "
              f"fitness ({out['fitness_kind']}) {out['fitness']:+.6f}, forward displacement "
              f"{out['forward']:+.6f} m{' UNSTABLE' if out['unstable'] else ''}")
        if args.video is not None:
            _draw(out["episode"], args.video)
        return 0
    out = replay(run_dir, overrides, stage, record=not args.no_record, cell=args.cell,
                 capture=args.video is not None)
    same = "equal to" if out["fitness"] == out["stored"] else f"differs by {out['fitness'] - out['stored']:+.3g} from"
    where = f" on {out['stored_sim']}" if out["stored_sim"] and out["stored_sim"] != out["sim"] else ""
    if out["cell"] is not None:
        described = ", ".join(f"{k} {v:.3g}" for k, v in (out["descriptors"] or {}).items())
        print(f"cell {out['cell']} ({described}), scored in generation {out['generation']}")
    print(f"replay on {out['sim']} at stage {out['stage']:.3f}: fitness {out['fitness']:+.6f} "
          f"({same} the stored {out['stored']:+.6f}{where}){' UNSTABLE' if out['unstable'] else ''}")
    for note in explain(out):
        print(note)
    if out["recording"]:
        print(f"recording: {out['recording']} (watch it: rerun {out['recording']}; "
              f"or without a display: python -m morphdev.render {out['recording']})")
    if args.video is not None:
        if out["episode"] is None:
            fail("the replay has no episode to draw: the controller is closed loop, and its evaluator returns no "
                 "joint targets to re-run with poses")
        _draw(out["episode"], args.video)
    return 0


def _draw(episode: tuple, out: Path) -> None:
    """Draw the replayed episode (body, trajectory) into ``out`` and say what was written."""
    from .render import draw_trajectory

    body, trajectory = episode
    done = draw_trajectory(body, trajectory, out)
    what = f"{done['frames']} of {done['of']} frames" if out.suffix == ".png" else \
        f"{done['frames']} frames at {done['fps']:g} fps"
    print(f"{out}: the replayed episode, {done['seconds']:.2f} s, {what}")


def _stage_and_overrides(items: list[str]) -> tuple[float | None, list[str]]:
    """Split ``stage=<x>`` from the config overrides."""
    stage = None
    overrides = []
    for o in items:
        if o.startswith("stage="):
            try:
                stage = float(o.split("=", 1)[1])
            except ValueError:
                fail(f"{o}: stage must be a number in [0, 1]")
            if not 0.0 <= stage <= 1.0:
                fail(f"{o}: stage must be in [0, 1]")
        else:
            overrides.append(o)
    return stage, overrides


if __name__ == "__main__":
    sys.exit(main())
