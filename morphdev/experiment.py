"""The generation loop of one run: grow, ask, evaluate, tell, store.

    for each generation g:
        stage   = growth.stage(g)
        body    = morphology.body(stage)
        batch   = learner.ask()
        results = evaluator.evaluate(body, batch)
        learner.tell(results.fitness)
        store(g, stage, results)
"""
from __future__ import annotations

import contextlib
import dataclasses
import platform
import random
import signal
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from . import __version__
from .config import ConfigError, RunConfig, validate_section
from .evaluator import SimulatorSpec
from .learner import OPEN_LOOP_INPUTS, input_size
from .registry import get_plugin_manager, get_registry
from . import checkpoint
from .cli import EXIT_WRITE_FAILED, Stopped, exit_code, stop_reason
from .progress import Progress, done_text
from .rundir import RunDir, WriteFailed, history_fields, locked, read_json

GROUPS = {"sim": "simulator", "morph": "morphology", "growth": "growth", "learner": "learner", "evaluator": "evaluator"}
N_INPUTS = OPEN_LOOP_INPUTS  # the open-loop inputs: sine and bias


@dataclass
class Plan:
    """A validated run: typed configs for every part, nothing built yet."""

    run: RunConfig
    names: dict[str, str]
    configs: dict[str, Any]

    def spec(self) -> SimulatorSpec:
        return SimulatorSpec(
            name=self.names["sim"],
            config=dataclasses.asdict(self.configs["sim"]) if dataclasses.is_dataclass(self.configs["sim"]) else {},
            episode=dataclasses.asdict(self.run.episode),
        )


def _section(cfg: DictConfig, key: str) -> dict:
    node = cfg.get(key)
    if node is None:
        raise ConfigError(f"{key}: missing; choose an option, e.g. {key}=<name>")
    data = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else node
    if not isinstance(data, dict):
        raise ConfigError(f"{key}={data}: must be a config group (e.g. {key}=<option>)")
    return data


def plan(cfg: DictConfig) -> Plan:
    """Validate a composed config against every schema; raise ConfigError (one line)."""
    registry = get_registry()
    top = {k: cfg[k] for k in ("generations", "seed", "episode", "progress") if k in cfg}
    run = validate_section(RunConfig, top, "")
    names, configs = {}, {}
    record = cfg.get("record")
    if record not in (None, False):
        section = _section(cfg, "record")
        names["record"] = section.get("name") or "rerun"
        configs["record"] = registry.config("recorder", names["record"], section, "record")
    for group, kind in GROUPS.items():
        section = _section(cfg, group)
        name = section.get("name")
        if not name:
            raise ConfigError(f"{group}.name: missing; known {kind}s: {', '.join(registry.names(kind))}")
        names[group] = name
        configs[group] = registry.config(kind, name, section, group)
    return Plan(run=run, names=names, configs=configs)


def _versions(spec: SimulatorSpec, learner, learner_name: str) -> dict:
    """Versions for summary.json, one format: library name -> version.

    Plugins report ``"4.0.1"``, ``"pybullet 3.2.7"`` or ``"cma 4.0, torch 2.5"``; a bare version
    is named after the plugin (the simulator object is cheap: it compiles models lazily).
    """
    simulator = spec.build()
    try:
        engine = simulator.engine_version()
    finally:
        simulator.close()
    versions = {"morphdev": __version__, "python": platform.python_version(), "numpy": np.__version__}
    versions.update(_named_versions(engine, spec.name))
    versions.update(_named_versions(learner.library_version(), learner_name))
    return versions


def _named_versions(text: str, default_name: str) -> dict:
    """``"cma 4.0, torch 2.5"`` -> ``{"cma": "4.0", "torch": "2.5"}``; ``"4.0.1"`` -> ``{default_name: "4.0.1"}``."""
    out = {}
    for part in str(text).split(","):
        words = part.split()
        if len(words) == 2:
            out[words[0]] = words[1]
        elif len(words) == 1 and words[0] not in ("none", "unknown"):
            out[default_name] = words[0]
    return out


def seed_everything(seed: int) -> None:
    """Python's and numpy's global generators; learners and engines seed their own."""
    random.seed(seed)
    np.random.seed(seed % 2**32)


def run_experiment(p: Plan, run_dir: Path, config: dict | None = None, options: dict | None = None, *,
                   label: str = "", bar: bool | None = None) -> dict:
    """Run the plan's generations in ``run_dir``; return the summary.

    ``config`` is the composed config (its fingerprint guards resume); ``options`` the config
    group choices (``morph: quadruped``), stored in best.json and summary.json for readers.
    ``label`` prefixes the console lines and ``bar`` forces the progress bar on or off
    (:class:`~morphdev.progress.Progress`; by default a bar on a terminal).

    If ``run_dir`` holds a checkpoint of the same config, the run continues after its last
    finished generation (bit-identically); a finished run is left as it is. The directory is
    locked for the run (:func:`~morphdev.rundir.locked`; RunDirBusy if another process holds
    it). Ctrl-C, SIGTERM (:class:`~morphdev.cli.Stopped`) and a failed write (disk full) stop
    the run with one line on stderr and ``SystemExit`` (codes in :mod:`morphdev.cli`); the
    files are then those of the last finished generation.
    """
    out = RunDir(run_dir)
    with locked(out.path):
        fp = checkpoint.fingerprint(config or {})
        saved = checkpoint.inspect(out.path, fp)
        first = saved["generation"] + 1 if saved is not None else 0
        report = Progress(p.run.generations, min(first, p.run.generations), enabled=p.run.progress,
                          bar=bar, label=label)
        try:
            summary = _run(p, out, fp, saved, dict(options or {}), report)
            report.end_bar()
            if p.run.progress:
                report.note(done_text(summary, out.path))
            return summary
        finally:
            report.close()


def _run(p: Plan, out: RunDir, fp: str, saved: dict | None, options: dict, report: Progress) -> dict:
    if saved is not None:
        if saved["generation"] >= p.run.generations - 1 and (out.path / "summary.json").exists():
            report.note(f"morphdev: run in {out.path} already finished ({saved['generation'] + 1} generations); "
                        "nothing to do")
            return _read_summary(out.path / "summary.json")
        if saved["learner"] is None:
            raise ConfigError(f"resume: learner {p.names['learner']} cannot restore its state; start a new run directory")

    seed_everything(p.run.seed)  # before the parts: learners may draw while they start
    hook = get_plugin_manager().hook
    rows: list[dict] = []
    evaluations, best_ever, first, wall_before = 0, -np.inf, 0, 0.0
    best_record = None
    last_saved = saved["generation"] if saved is not None else -1
    evaluator = recorder = None
    try:
        morphology, growth, learner, evaluator, recorder = build_parts(p, out.path)
        describe = _description(p, options, growth)
        if saved is not None:
            learner.load_state(saved["learner"])
            checkpoint.set_rng_state(saved["rng"])
            rows, evaluations, best_ever = saved["rows"], saved["evaluations"], saved["best_ever"]
            best_record, wall_before = saved.get("best"), float(saved.get("wall_s", 0.0))
            first = saved["generation"] + 1
            report.note(f"morphdev: resuming {out.path} after generation {saved['generation']}")
            if best_record is not None and not (out.path / "best.json").exists():
                out.write_best(best_record)  # moved away (or lost): the checkpoint holds it
            for row in rows if recorder else ():
                recorder.generation(row)
        note = growth_note(growth, p.run.generations, describe["growth"])
        if note:
            report.note(note)
        fields = history_fields(learner.history_columns)
        out.write_history(rows, fields)  # the header (and, on resume, the checkpoint's rows)
        started = time.perf_counter()
        report.start()
        for g in range(first, p.run.generations):
            t0 = time.perf_counter()
            stage = float(growth.stage(g))
            body = morphology.body(stage)
            candidates = learner.ask()
            result = evaluator.evaluate(body, candidates)
            learner.tell(result.fitness)
            fit = result.fitness
            evaluations += len(fit)
            grown = float(morphology.growth_quantity(stage))
            if fit.max() > best_ever:
                best_ever = float(fit.max())
                best_record = {
                    "learner": p.names["learner"], "fitness": best_ever, "generation": g, "stage": stage,
                    "leg_length_m": grown, **describe["best"], "sim": p.names["sim"], "controller": learner.best(),
                }
                out.write_best(best_record)
            row = history_row(g, stage, grown, result, best_ever, evaluations, time.perf_counter() - t0)
            row.update(learner_values(learner))
            rows.append(row)
            # The checkpoint is the commit point: whatever was written before it (best.json,
            # the row) is rewritten identically when the generation is run again on resume.
            size = out.append_history(row, fields)
            try:
                checkpoint.save(out.path, {
                    "fingerprint": fp, "generation": g, "learner": _learner_state(learner),
                    "rng": checkpoint.rng_state(), "rows": rows, "evaluations": evaluations,
                    "best_ever": best_ever, "best": best_record,
                    "wall_s": round(wall_before + time.perf_counter() - started, 3),
                })
            except WriteFailed:
                with contextlib.suppress(OSError):
                    out.truncate_history(size)  # history.csv stays that of the last saved generation
                raise
            last_saved = g
            if recorder is not None:
                _record(recorder, evaluator, body, result, row, g == p.run.generations - 1)
            report.generation(row)
            hook.morphdev_generation_end(generation=g, record=row, run_dir=str(out.path))
        last = rows[-1]
        summary = {
            "final_best": last["best"], "best_ever": best_ever, "generations": len(rows),
            "seed": p.run.seed, "evaluations": evaluations, "unstable": int(sum(r["unstable"] for r in rows)),
            "wall_s": round(wall_before + time.perf_counter() - started, 3),
            "final_stage": last["stage"], "final_leg_length_m": last["leg_length_m"],
            **describe["summary"], "versions": _versions(evaluator.spec, learner, p.names["learner"]),
        }
        out.write_summary(summary)
    except KeyboardInterrupt as stop:
        _quiet_stop()
        report.end_bar()  # the bar's line ends before the message
        lead = "" if isinstance(stop, Stopped) else "\n"  # after the terminal's ^C
        report.note(f"{lead}morphdev: {stop_reason(stop)}; {_saved_text(last_saved, out.path)}", error=True)
        raise SystemExit(exit_code(stop)) from None
    except WriteFailed as err:
        _quiet_stop()
        report.end_bar()
        report.note(f"morphdev: error: {err}; {_saved_text(last_saved, out.path)} once there is room again",
                    error=True)
        raise SystemExit(EXIT_WRITE_FAILED) from None
    finally:
        if recorder is not None:
            recorder.close()
        if evaluator is not None:
            evaluator.close()
    return summary


def _description(p: Plan, options: dict, growth) -> dict:
    """What a reader of best.json and summary.json needs to know the run without its config.

    ``options`` (the config group choices, ``morph: octopod``) and ``names`` (the registered
    plugin building each part, ``morph: legged``) get the same groups in the same order.
    """
    groups = [g for g in (*GROUPS, "record") if g in p.names]
    chosen = {g: options.get(g, p.names[g]) for g in groups}
    morph_cfg = p.configs["morph"]
    body = {"morph": chosen["morph"], "morph_plugin": p.names["morph"]}
    if getattr(morph_cfg, "legs", None) is not None:
        body["legs"] = morph_cfg.legs
    if getattr(morph_cfg, "grows", None) is not None:
        body["grows"] = morph_cfg.grows
    schedule = dataclasses.asdict(p.configs["growth"]) if dataclasses.is_dataclass(p.configs["growth"]) else {}
    grow = {"option": chosen["growth"], **schedule, "ends_at": int(growth.ends_at())}
    summary = {**body, "growth": grow, "options": chosen, "names": {g: p.names[g] for g in groups}}
    if "experiment" in options:
        summary["experiment"] = options["experiment"]
    return {"best": {**body, "growth": grow}, "summary": summary, "growth": grow}


def growth_note(growth, generations: int, grow: dict) -> str:
    """One line when the run ends before its growth does (empty otherwise)."""
    last = float(growth.stage(generations - 1))
    if last >= 1.0:
        return ""
    keys = ", ".join(f"{k}={v}" for k, v in grow.items() if k not in ("option", "ends_at"))
    ends = grow["ends_at"]
    schedule = f"growth={grow['option']}" + (f" ({keys})" if keys else "")
    stops = f"the body stops at stage {last:.3f}"
    if ends <= generations - 1:  # a schedule that does not say when it ends (ends_at's default 0)
        return (f"morphdev: note: {schedule} has not ended by this run's last generation {generations - 1} "
                f"(generations={generations}): {stops}")
    return (f"morphdev: note: {schedule} ends at generation {ends}, after this run's last generation "
            f"{generations - 1} (generations={generations}): {stops}; generations={ends + 1} or more grows it fully")


def _saved_text(last_saved: int, path: Path) -> str:
    """What is on disk after a stop, and what to do about it."""
    if last_saved < 0:
        return f"nothing saved yet in {path}; run the same command again to start the run"
    return f"generations up to {last_saved} are saved in {path}; run the same command again to resume"


def _quiet_stop() -> None:
    """Ignore further Ctrl-C and SIGTERM while the stopping run closes its workers.

    A second Ctrl-C would otherwise interrupt the (bounded) cleanup with a traceback; what
    matters is already on disk.
    """
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
    except ValueError:  # not the main thread: signals are not ours to set
        pass


def _read_summary(path: Path) -> dict:
    try:
        return read_json(path)
    except (OSError, ValueError) as err:
        raise ConfigError(f"resume: {path} is unreadable ({type(err).__name__}: {err}); move it away and run "
                          "the same command again: it is rewritten from checkpoint.json") from None


def build_parts(p: Plan, run_dir: Path) -> tuple:
    """The run's morphology, growth schedule, learner, evaluator and recorder (or None)."""
    registry = get_registry()

    def make(kind: str, group: str, **kwargs):
        return registry.entry(kind, p.names[group]).factory(p.configs[group], **kwargs)

    morphology = make("morphology", "morph")
    growth = make("growth", "growth")
    n_outputs = morphology.body(growth.stage(0)).n_controls
    learner = make("learner", "learner", n_inputs=input_size(p.configs["learner"], n_outputs), n_outputs=n_outputs, seed=p.run.seed)
    evaluator = make("evaluator", "evaluator", spec=p.spec())
    recorder = make("recorder", "record", run_dir=run_dir, names=p.names) if "record" in p.names else None
    return morphology, growth, learner, evaluator, recorder


def history_row(g: int, stage: float, grown: float, result, best_ever: float, evaluations: int, wall: float) -> dict:
    """One generation's row of history.csv (fitness statistics over the population)."""
    fit = result.fitness
    return {
        "generation": g, "stage": stage, "leg_length_m": float(grown),
        "best": float(fit.max()), "best_ever": best_ever, "median": float(np.median(fit)),
        "mean": float(np.mean(fit)), "q25": float(np.percentile(fit, 25)), "q75": float(np.percentile(fit, 75)),
        "evaluations": evaluations, "unstable": int(result.unstable.sum()), "wall_s": round(wall, 3),
    }


def learner_values(learner) -> dict:
    """The learner's own history.csv values for the generation just told, checked against
    the columns it declared (a mismatch would shift or drop cells of history.csv)."""
    values = learner.history_values()
    if set(values) != set(learner.history_columns):
        raise RuntimeError(f"{type(learner).__name__}.history_values() returned {sorted(values)}; "
                           f"its history_columns are {list(learner.history_columns)}")
    # numpy scalars as plain numbers: history.csv writes repr(), the checkpoint JSON
    return {k: values[k].item() if hasattr(values[k], "item") else values[k] for k in learner.history_columns}


def _record(recorder, evaluator, body, result, row: dict, last: bool) -> None:
    """Scalars every generation; the best individual's episode, re-simulated with poses, when wanted."""
    recorder.generation(row)
    g = row["generation"]
    if result.targets is not None and recorder.wants(g, last):
        best = int(np.argmax(result.fitness))
        recorder.episode(g, body, evaluator.local_simulator().trajectory(body, result.targets[best]))


def _learner_state(learner) -> dict | None:
    """The learner's state, or None for a learner that cannot save one (no resume then)."""
    try:
        return learner.state()
    except NotImplementedError:
        return None
