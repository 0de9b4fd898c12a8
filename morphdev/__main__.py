"""``python -m morphdev [overrides]``: compose the Hydra config, validate it, run.

Examples::

    python -m morphdev                                   # the paper's default run
    python -m morphdev sim=pybullet morph=octopod growth.until=100
    python -m morphdev -m morph=quadruped,hexapod growth.until=0,20 'seed=range(3)'

Run again, the same command continues its newest unfinished run (``resume=new``: a fresh
one); see docs/concepts.md, "Resuming".
"""
from __future__ import annotations

import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from .exits import EXIT_BUSY, Stopped, exit_code, fail, stop_on_signals, stop_reason
from .plugins import use_plugin_configs
from .precheck import CONFIG_MODULE, precheck, task_overrides
from .resume import resume_overrides, split_fresh
from .config import ConfigError


@hydra.main(version_base="1.3", config_path=f"pkg://{CONFIG_MODULE}", config_name="config")
def hydra_app(cfg: DictConfig) -> float:
    """One run (or one job of a sweep) in Hydra's output directory."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    from .cores import cap_workers, concurrent_jobs
    from .experiment import plan, run_experiment
    from .rundir import RunDirBusy

    try:
        p = plan(cfg)
    except ConfigError as err:
        fail(str(err))
    hc = HydraConfig.get()
    jobs = concurrent_jobs(hc)
    cap_workers(p.configs["evaluator"], jobs, population=getattr(p.configs["learner"], "population", None))
    run_dir = Path(hc.runtime.output_dir)
    # A sweep's jobs share one console: each line says whose it is, and jobs running side by
    # side print lines (their bars would overwrite each other).
    sweep = hc.mode == RunMode.MULTIRUN
    label = f"job {hc.job.num}: " if sweep else ""
    try:
        choices = {k: v for k, v in hc.runtime.choices.items() if not k.startswith("hydra")}
        summary = run_experiment(p, run_dir, OmegaConf.to_container(cfg, resolve=True), options=choices,
                                 label=label, bar=False if jobs > 1 else None)
    except ConfigError as err:
        fail(str(err))
    except RunDirBusy as err:
        from .resume import BUSY_GIVEN, BUSY_SWEEP

        fail(err.advised(BUSY_SWEEP if sweep else BUSY_GIVEN), EXIT_BUSY)
    return summary["final_best"]


def sweep_end(sweep_dir: str) -> str:
    """The sweep's last line: how many runs finished, and the command that analyzes them."""
    from .rundir import finished

    # A job's directory holds Hydra's record of it (or its history); other folders there are
    # not runs (a tracker's store, mlruns/).
    jobs = [d for d in Path(sweep_dir).iterdir() if d.is_dir() and not d.name.startswith(".")
            and ((d / ".hydra").is_dir() or (d / "history.csv").exists())]
    done = sum(finished(d) for d in jobs)
    return (f"morphdev: sweep done: {done} of {len(jobs)} runs finished in {sweep_dir}; "
            f"analyze it: python -m morphdev.analyze {sweep_dir}")


def help_text(overrides: list[str]) -> str:
    """``--help``: the groups and their options, then every key of this command line's config
    with its value, allowed values and meaning (other options: ``group=option --help``)."""
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    from .config import RunConfig, key_help
    from .experiment import plan
    from .plugins import GROUP_KINDS, SCHEMA_GROUP, get_registry

    GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
            loader = GlobalHydra.instance().config_loader()
            try:
                cfg = compose(config_name="config", overrides=overrides, return_hydra_config=True)
                p = plan(cfg)
            except ConfigError as err:
                fail(str(err))
            except Exception as err:
                fail(str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__)
            # the stored schemas are a group too (schema/<group>/<name>), not options to choose
            groups = [f"{g}: {', '.join(loader.get_group_options(g))}"
                      for g in sorted(loader.list_groups("")) if g not in ("hydra", SCHEMA_GROUP)]
    finally:
        GlobalHydra.instance().clear()
    registry = get_registry()
    choices = {k: v for k, v in cfg.hydra.runtime.choices.items() if not k.startswith("hydra")}
    sections = [("top level", key_help(RunConfig, "", p.run))]
    for group, kind in GROUP_KINDS.items():
        if group not in p.names:
            continue
        schema = registry.entry(kind, p.names[group]).config
        if schema is not None:
            option = f"{group}={choices[group]}" if group in choices else f"{group} ({group}=false: none)"
            sections.append((f"{option} ({kind} plugin {p.names[group]})", key_help(schema, group, p.configs[group])))
    lines = [cfg.hydra.help.header.rstrip(), "",
             "Usage: python -m morphdev [group=option ...] [key=value ...] [resume=<run dir>|new] [-m] [--cfg job]",
             "", "== Configuration groups ==", "Compose your configuration from those groups (group=option)", "",
             *groups, "", "== Keys ==",
             "Every key of this command line's config: key=value (allowed) meaning. Another option's keys:",
             "python -m morphdev <group>=<option> --help", ""]
    for title, rows in sections:
        lines.append(f"{title}:")
        if not rows:  # an option whose plugin has no settings of its own (development=schedule)
            lines += ["  (no keys)", ""]
            continue
        cells = [(f"{key}={_plain(value)}", f"({allowed})" if allowed else "", text) for key, value, allowed, text in rows]
        w0 = max(len(c[0]) for c in cells)
        w1 = max(len(c[1]) for c in cells)
        lines += [f"  {a:<{w0}}  {b:<{w1}}  {c}".rstrip() for a, b, c in cells]
        lines.append("")
    lines += [cfg.hydra.help.footer.rstrip(), "Hydra's own flags: --hydra-help"]
    return "\n".join(lines)


def _plain(value) -> str:
    """A value as it is written on the command line (lists as [a,b])."""
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(map(str, value)) + "]"
    if isinstance(value, bool):
        return str(value).lower()
    return "null" if value is None else str(value)


def _print(text: str) -> None:
    """Print, quietly when the reader has gone (``| head``)."""
    import os

    try:
        print(text, flush=True)
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit


def main() -> None:
    """The command line: resume= and plugin search path, --help, the precheck, then Hydra."""
    stop_on_signals()
    try:
        argv, fresh = split_fresh(sys.argv[1:])
        argv = resume_overrides(argv)
        use_plugin_configs()  # every plugin's schemas and option files, for Hydra
        if any(a in ("--help", "-h") for a in argv):
            _print(help_text(task_overrides(argv)))
            return
        argv, sweep_dir = precheck(argv, fresh)
        sys.argv = [sys.argv[0], *argv]
        hydra_app()
        if sweep_dir is not None and Path(sweep_dir).is_dir():
            print(sweep_end(sweep_dir), flush=True)
    except KeyboardInterrupt as stop:
        # Outside the generation loop (which reports what it saved): no generation was cut short.
        lead = "" if isinstance(stop, Stopped) else "\n"  # after the terminal's ^C
        print(f"{lead}morphdev: {stop_reason(stop)}; run the same command again to start or resume the run",
              file=sys.stderr, flush=True)
        raise SystemExit(exit_code(stop)) from None


if __name__ == "__main__":
    main()
