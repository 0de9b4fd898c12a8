"""The generation loop of one run: ask, develop, evaluate, tell, then the generation's hooks.

    for each generation g:
        batch   = learner.ask()
        lives   = development.lifetimes(g, batch.size, batch.genes)   # bodies over their lifetimes
        results = evaluator.evaluate(lives.body, batch, growth=lives.growth)
        learner.observe(results, lives.body)  # the raw outcomes; a no-op but for QD learners
        learner.tell(results.fitness)
        writer.wait()                         # generation g-1's files are on disk
        hooks.morphdev_generation_save(...)   # history.csv row; best.json, checkpoint.json queued
        hooks.morphdev_generation_end(...)    # recorder, progress, third-party reporters

The files and lines a run leaves are hook implementations registered for the run
(:mod:`morphdev.outputs`, :class:`~morphdev.progress.Progress`, a recorder plugin's).
best.json and the checkpoint are written by the run's writer thread (:mod:`morphdev.writer`)
while the next generation simulates; the run waits for it before summary.json and when it
stops, so the files on disk are always those of whole generations.
"""
from __future__ import annotations

import dataclasses
import gc
import random
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from .bodycheck import check_body
from .config import ConfigError, RunConfig, validate_section
from .evaluator import SimulatorSpec
from .learner import OPEN_LOOP_INPUTS, input_size
from .plugins import GROUP_KINDS, get_plugin_manager, get_registry
from . import checkpoint, runindex
from .exits import EXIT_WRITE_FAILED, Stopped, exit_code, ignore_stops, restore_handlers, stop_reason
from .individuals import available as individuals_available
from .outputs import core_outputs, summary_of
from .progress import Progress, done_text
from .run import Run
from .rundir import RunDir, WriteFailed, locked, read_json

N_INPUTS = OPEN_LOOP_INPUTS  # the open-loop inputs: sine and bias
# A config composed before developments were a group (an older run's) means the paper's.
DEFAULT_DEVELOPMENT = {"name": "schedule"}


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
            contacts=self.needs_contacts(),
        )

    def needs_contacts(self) -> bool:
        """Whether the learner reads ground contacts (:meth:`morphdev.learner.Learner.needs_contacts`)."""
        factory = get_registry().entry("learner", self.names["learner"]).factory
        check = getattr(factory, "needs_contacts", None)
        return bool(check(self.configs["learner"])) if callable(check) else False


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
    top = {k: cfg[k] for k in ("generations", "seed", "episode", "progress", "individuals") if k in cfg}
    run = validate_section(RunConfig, top, "")
    if run.individuals and not individuals_available():
        raise ConfigError("individuals=true: writing individuals.parquet needs pyarrow; "
                          "pip install 'morphdev[individuals]', or individuals=false")
    names, configs = {}, {}
    record = cfg.get("record")
    if record not in (None, False):
        section = _section(cfg, "record")
        if not section.get("name"):
            raise ConfigError(f"record.name: missing; known recorders: {', '.join(registry.names('recorder'))}")
        names["record"] = section["name"]
        configs["record"] = registry.config("recorder", names["record"], section, "record")
    for group, kind in GROUP_KINDS.items():
        if group == "record":
            continue  # above: it may be false
        if group == "tracker" and cfg.get("tracker") is None:
            continue  # tracker=none, the default: its option adds no section
        section = _section(cfg, group) if group != "development" or "development" in cfg else DEFAULT_DEVELOPMENT
        name = section.get("name")
        if not name:
            raise ConfigError(f"{group}.name: missing; known {kind}s: {', '.join(registry.names(kind))}")
        names[group] = name
        configs[group] = registry.config(kind, name, section, group)
    p = Plan(run=run, names=names, configs=configs)
    check_development(p)
    return p


def check_development(p: Plan) -> None:
    """Refuse, before any work, a body that cannot start right (:mod:`morphdev.bodycheck`: at
    stages 0 and 1, between which every development's bodies lie) and a development that the
    morphology, simulator or learner cannot carry out (``ConfigError``, one line naming the
    keys). Builds the morphology, schedule and development, which import no engine and
    simulate nothing."""
    morphology = make_part(p, "morphology", "morph")
    morphology_facts(morphology, p.names["morph"])
    for stage in (0.0, 1.0):
        check_body(morphology.body(stage), f"morphology {p.names['morph']} at stage {stage:g}")
    check_fall(p, morphology)
    development = build_development(p, morphology, make_part(p, "growth", "growth"))
    if development.genes:
        learner_factory(p, len(development.genes))
    check_contacts(p)


def check_contacts(p: Plan) -> None:
    """Refuse (``ConfigError``, one line) a learner that reads ground contacts on a simulator
    that cannot report them (``Simulator.reports_contacts``, stated on its registered factory)."""
    if not p.needs_contacts():
        return
    reports = lambda name: bool(getattr(get_registry().entry("simulator", name).factory, "reports_contacts", False))
    if not reports(p.names["sim"]):
        able = [n for n in get_registry().names("simulator") if reports(n)]
        raise ConfigError(f"learner={p.names['learner']}: its descriptor reads the feet's ground contacts, which "
                          f"sim={p.names['sim']} does not report; use {' or '.join(f'sim={n}' for n in able) or 'none'}, "
                          "or a descriptor without contacts (learner/descriptor=displacement)")


def check_fall(p: Plan, morphology) -> None:
    """Refuse (``ConfigError``, one line) an ``episode.fall`` the run cannot score: on a
    simulator that does not report its root's path, or with ``touch`` on a body whose root
    starts within ``fall_height`` of the ground (every episode would count as fallen at once)."""
    ep = p.run.episode
    if ep.fall == "none":
        return
    sim = p.names["sim"]
    if not getattr(get_registry().entry("simulator", sim).factory, "reports_root_path", False):
        able = [n for n in get_registry().names("simulator")
                if getattr(get_registry().entry("simulator", n).factory, "reports_root_path", False)]
        raise ConfigError(f"episode.fall={ep.fall}: sim={sim} does not report its root's path, which a fall is "
                          f"judged on; use episode.fall=none, or {' or '.join(f'sim={n}' for n in able) or 'none'}")
    if ep.fall_when in ("touch", "tilt_or_touch"):
        from .bodycheck import link_positions

        for stage in (0.0, 1.0):
            body = morphology.body(stage)
            root = body.root
            low = link_positions(body)[root.name][2] + root.center[2] - root.size[2] / 2
            if low <= ep.fall_height:
                raise ConfigError(
                    f"episode.fall_when={ep.fall_when}: morphology {p.names['morph']}'s root link starts "
                    f"{low * 1000:.1f} mm above the ground at stage {stage:g}, within episode.fall_height="
                    f"{ep.fall_height:g} m: every episode would count as fallen from its start; use "
                    "episode.fall_when=tilt, or a lower episode.fall_height")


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
    it). Ctrl-C, SIGTERM (:class:`~morphdev.exits.Stopped`) and a failed write (disk full) stop
    the run with one line on stderr and ``SystemExit`` (codes in :mod:`morphdev.exits`); the
    files are then those of the last finished generation.

    What a generation leaves behind is written by hook implementations (:mod:`morphdev.hookspecs`):
    the core registers its own for the run (:mod:`morphdev.outputs`, the progress lines), a
    recorder plugin its recorder.
    """
    out = RunDir(run_dir)
    with locked(out.path):
        fp = checkpoint.fingerprint(config or {})
        saved = checkpoint.inspect(out.path, fp)
        first = saved["generation"] + 1 if saved is not None else 0
        quantity = make_part(p, "morphology", "morph").quantity
        report = Progress(p.run.generations, min(first, p.run.generations), enabled=p.run.progress,
                          bar=bar, label=label, quantity=quantity)
        runindex.note_unfinished(out.path, fp, p.run.generations)
        try:
            summary = _run(p, out, fp, saved, dict(options or {}), report)
            runindex.note_finished(out.path)
            report.end_bar()
            if p.run.progress:
                report.note(done_text(summary, out.path, quantity))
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
    run = evaluator = None
    ended = frozen = False
    handlers: dict = {}  # the signal handlers a stop set aside while it cleans up
    try:
        parts = build_parts(p)
        evaluator = parts[3]
        run = Run(p, out, fp, parts, _description(p, options, parts[0], parts[1]), get_plugin_manager())
        if saved is not None:
            run.rows, run.evaluations, run.best_ever = saved["rows"], saved["evaluations"], saved["best_ever"]
            run.best, run.wall_before = saved.get("best"), float(saved.get("wall_s", 0.0))
            run.last_saved = saved["generation"]
            report.note(f"morphdev: resuming {out.path} after generation {saved['generation']}")
        note = growth_note(run.growth, p.run.generations, run.description["growth"], p.names["growth"])
        note = note if p.names["development"] == "schedule" else ""  # the schedule narrows a lifetime
        if note:
            report.note(note)
        for plugin in (*core_outputs(p.run.individuals), report):
            run.register(plugin)
        hook.morphdev_run_start(run=run)
        if saved is not None:  # last: nothing a plugin does while it starts moves the generators
            run.learner.load_state(saved["learner"])
            checkpoint.set_rng_state(saved["rng"])
        frozen = _freeze_long_lived()
        run.started = time.perf_counter()
        for g in range(run.last_saved + 1, p.run.generations):
            _generation(run, g, hook)
        run.writer.wait()  # the last generation's checkpoint, before summary.json says the run is done
        summary = summary_of(run)
        hook.morphdev_run_end(run=run, summary=summary)
        ended = True
    except KeyboardInterrupt as stop:
        handlers = _quiet_stop()
        failed = _drain(run)  # the generation on its way to disk is saved before the message names it
        report.end_bar()  # the bar's line ends before the message
        if isinstance(failed, WriteFailed):
            _write_failed(report, failed, run, saved, out.path)
        lead = "" if isinstance(stop, Stopped) else "\n"  # after the terminal's ^C
        report.note(f"{lead}morphdev: {stop_reason(stop)}; {_saved_text(_last_saved(run, saved), out.path)}",
                    error=True)
        raise SystemExit(exit_code(stop)) from None
    except WriteFailed as err:
        handlers = _quiet_stop()
        _drain(run)
        report.end_bar()
        _write_failed(report, err, run, saved, out.path)
    finally:
        if frozen:
            gc.unfreeze()
        if run is not None:
            try:
                _drain(run)  # nothing is written into the directory once the run lets go of it
                if not ended:
                    hook.morphdev_run_end(run=run, summary=None)
            finally:
                run.unregister_all()
        try:
            if evaluator is not None:
                evaluator.close()
        finally:
            # The process may go on after the run (a test, a notebook, a caller's loop), and
            # the processes it starts inherit ignored signals.
            restore_handlers(handlers)
    return summary


def _freeze_long_lived() -> bool:
    """Leave what exists before the first generation (modules, configs, models, the parts)
    out of the cyclic garbage collector's passes for the run; True if this call froze it.

    A generation makes and drops many small objects (a NEAT population's genes), and each of
    the collector's full passes otherwise walks every object the process holds.
    """
    if gc.get_freeze_count():  # a caller froze its own objects: theirs to unfreeze
        return False
    gc.collect()
    gc.freeze()
    return True


def _generation(run: Run, g: int, hook) -> None:
    """Ask, develop, evaluate, tell; then the generation's hooks store and report it."""
    t0 = time.perf_counter()
    candidates = run.learner.ask()
    lives = run.development.lifetimes(g, candidates.size, development_genes(run.development, candidates))
    result = run.evaluator.evaluate(lives.body, candidates, growth=lives.growth)
    observe = getattr(run.learner, "observe", None)  # Learner's; a duck-typed learner may lack it
    if observe is not None:
        observe(result, lives.body)
    run.learner.tell(result.fitness)
    fit = result.fitness
    run.evaluations += len(fit)
    run.improved = bool(fit.max() > run.best_ever)
    if run.improved:
        run.best_ever = float(fit.max())
    stage = lives.stage
    grown = float(run.morphology.growth_quantity(lives.quantity_stage))
    row = history_row(g, stage, (run.quantity.name, grown), result, run.best_ever, run.evaluations,
                      time.perf_counter() - t0)
    row.update(learner_values(run.learner))
    row.update(run.development.history_values(lives))
    if result.fallen is not None:  # episode.fall: the episodes that fell
        row["fallen"] = int(result.fallen.sum())
    run.rows.append(row)
    run.generation, run.stage, run.body, run.result, run.lifetimes = g, stage, lives.body, result, lives
    # One generation in flight: the previous one's files are on disk (or its failed write is
    # raised here) before this one's are queued.
    run.writer.wait()
    hook.morphdev_generation_save(generation=g, record=row, run=run)
    hook.morphdev_generation_end(generation=g, record=row, run_dir=str(run.path), run=run)


def _drain(run: Run | None) -> BaseException | None:
    """Let the run's writer finish the generation it is writing; its error, if a write failed."""
    return run.writer.close() if run is not None else None


def _write_failed(report: Progress, err: WriteFailed, run: Run | None, saved: dict | None, path: Path) -> None:
    report.note(f"morphdev: error: {err}; {_saved_text(_last_saved(run, saved), path, ' once there is room')}",
                error=True)
    raise SystemExit(EXIT_WRITE_FAILED) from None


def _last_saved(run: Run | None, saved: dict | None) -> int:
    """The last generation whose checkpoint is on disk (-1: none)."""
    if run is not None:
        return run.last_saved
    return saved["generation"] if saved is not None else -1


# The keys of best.json and summary.json that the run writes itself: a morphology's
# description() may not set them.
RUN_DESCRIPTION_KEYS = frozenset({
    "growth", "development", "options", "names", "experiment",  # the run's description
    "learner", "fitness", "generation", "stage", "sim", "controller",  # best.json
    "final_best", "best_ever", "generations", "seed", "evaluations", "unstable", "wall_s", "final_stage",
    "versions",  # summary.json
})


def morphology_facts(morphology, name: str) -> dict:
    """The morphology's :meth:`~morphdev.morphology.Morphology.description`, refused
    (``ConfigError``, one line) where it would set a key the run writes itself."""
    facts = dict(morphology.description() or {})
    own = {"morph", "morph_plugin", morphology.quantity.name}
    taken = sorted(str(k) for k in facts if k in RUN_DESCRIPTION_KEYS or k in own or str(k).startswith("final_"))
    if taken:
        raise ConfigError(f"morphology {name}: description() sets {', '.join(taken)}, which the run writes "
                          "itself into best.json and summary.json; give those facts other names")
    return facts


def _description(p: Plan, options: dict, morphology, growth) -> dict:
    """What a reader of best.json and summary.json needs to know the run without its config.

    ``options`` (the config group choices, ``morph: octopod``) and ``names`` (the registered
    plugin building each part, ``morph: legged``) get the same groups in the same order;
    ``morph`` is the option and ``morph_plugin`` the plugin. A run given no options (built
    in-process, not by Hydra) has none to name: they are null there, never the plugin's
    name (an option of a group and a plugin of its kind are two name spaces). What else
    names the body is the morphology's own :meth:`~morphdev.morphology.Morphology.description`.
    """
    groups = [g for g in GROUP_KINDS if g in p.names]
    # ``record`` is a section of config.yaml, not a group: the recorder it names is the choice.
    chosen = {g: options.get(g, p.names[g] if g == "record" else None) for g in groups}
    body = {"morph": chosen["morph"], "morph_plugin": p.names["morph"]}
    body.update(morphology_facts(morphology, p.names["morph"]))
    schedule = dataclasses.asdict(p.configs["growth"]) if dataclasses.is_dataclass(p.configs["growth"]) else {}
    grow = {"option": chosen["growth"], **schedule, "ends_at": int(growth.ends_at())}
    dev_cfg = p.configs["development"]
    settings = dataclasses.asdict(dev_cfg) if dataclasses.is_dataclass(dev_cfg) else {}
    develop = {"option": chosen["development"], **settings}
    summary = {**body, "growth": grow, "development": develop, "options": chosen,
               "names": {g: p.names[g] for g in groups}}
    if "experiment" in options:
        summary["experiment"] = options["experiment"]
    return {"best": {**body, "growth": grow, "development": develop}, "summary": summary, "growth": grow}


def growth_note(growth, generations: int, grow: dict, plugin: str = "?") -> str:
    """One line when the run ends before its growth does (empty otherwise); ``plugin`` names
    the schedule of a run given no option (``grow["option"]`` null)."""
    last = float(growth.stage(generations - 1))
    if last >= 1.0:
        return ""
    keys = ", ".join(f"{k}={v}" for k, v in grow.items() if k not in ("option", "ends_at"))
    ends = grow["ends_at"]
    schedule = (f"growth={grow['option']}" if grow["option"] else f"growth plugin {plugin}") + (f" ({keys})" if keys else "")
    stops = f"the body stops at stage {last:.3f}"
    if ends <= generations - 1:  # a schedule that does not say when it ends (ends_at's default 0)
        return (f"morphdev: note: {schedule} has not ended by this run's last generation {generations - 1} "
                f"(generations={generations}): {stops}")
    return (f"morphdev: note: {schedule} ends at generation {ends}, after this run's last generation "
            f"{generations - 1} (generations={generations}): {stops}; generations={ends + 1} or more grows it fully")


def _saved_text(last_saved: int, path: Path, when: str = "") -> str:
    """What is on disk after a stop, and what to do about it (``when``: after what)."""
    if last_saved < 0:
        return f"nothing saved yet in {path}; run the same command again{when} to start the run"
    return (f"generations up to {last_saved} are saved in {path}; run the same command again{when} to resume "
            f"(from any directory: python -m morphdev resume={Path(path).resolve()})")


def _quiet_stop() -> dict:
    """Ignore further Ctrl-C and SIGTERM while the stopping run closes its workers; return
    the handlers set aside, which the run restores when it has closed them.

    A second Ctrl-C would otherwise interrupt the (bounded) cleanup with a traceback; what
    matters is already on disk.
    """
    return ignore_stops()


def _read_summary(path: Path) -> dict:
    try:
        return read_json(path)
    except (OSError, ValueError) as err:
        raise ConfigError(f"resume: {path} is unreadable ({type(err).__name__}: {err}); move it away and run "
                          "the same command again: it is rewritten from checkpoint.json") from None


def make_part(p: Plan, kind: str, group: str, **kwargs):
    """Build the part of ``kind`` that config group ``group`` names, with its validated config."""
    return get_registry().entry(kind, p.names[group]).factory(p.configs[group], **kwargs)


def build_parts(p: Plan) -> tuple:
    """The run's morphology, growth schedule, learner, evaluator and development."""
    def make(kind: str, group: str, **kwargs):
        return make_part(p, kind, group, **kwargs)

    morphology = make("morphology", "morph")
    growth = make("growth", "growth")
    development = build_development(p, morphology, growth)
    n_outputs = morphology.body(growth.stage(0)).n_controls
    learner = build_learner(p, n_outputs, len(development.genes))
    evaluator = make("evaluator", "evaluator", spec=p.spec())
    return morphology, growth, learner, evaluator, development


def build_development(p: Plan, morphology, growth):
    """The run's development (:mod:`morphdev.development`), refused (``ConfigError``, one
    line) on a simulator that cannot move growth joints within an episode when it needs to."""
    development = make_part(p, "development", "development", morphology=morphology, schedule=growth,
                            episode=p.spec().episode_config())
    name = p.names["development"]
    if (development.within_lifetime or development.genes) and not simulator_moves_growth(p.names["sim"]):
        able = [n for n in get_registry().names("simulator") if simulator_moves_growth(n)]
        raise ConfigError(f"development={name}: sim={p.names['sim']} cannot give each individual its own growth "
                          "or move growth joints within an episode; use development=schedule, or a simulator "
                          f"that can ({', '.join(f'sim={n}' for n in able) or 'none registered can'})")
    return development


def simulator_moves_growth(name: str) -> bool:
    """Whether simulator ``name`` takes a growth plan (``Simulator.lifetime_growth``, which its
    registered factory states as an attribute so that nothing is built to ask)."""
    return bool(getattr(get_registry().entry("simulator", name).factory, "lifetime_growth", False))


def build_learner(p: Plan, n_outputs: int, n_genes: int = 0):
    """The run's learner for a body with ``n_outputs`` controlled joints; with ``n_genes``
    development genes per genome (``development_genes=``, passed only then, so that a learner
    written before developments keeps working where none are evolved)."""
    kwargs = {"n_inputs": input_size(p.configs["learner"], n_outputs), "n_outputs": n_outputs, "seed": p.run.seed}
    if n_genes:
        kwargs["development_genes"] = n_genes
    factory = learner_factory(p, n_genes)
    if getattr(factory, "behaviour_descriptors", False):  # a quality-diversity learner (Learner's docstring)
        kwargs["body"] = make_part(p, "morphology", "morph").body(make_part(p, "growth", "growth").stage(0))
        kwargs["episode"] = p.spec().episode_config()
    return factory(p.configs["learner"], **kwargs)


def learner_factory(p: Plan, n_genes: int = 0):
    """The run's learner factory; refused (``ConfigError``) if ``n_genes`` development genes
    are to be evolved and the factory does not say it evolves them (``development_genes``)."""
    factory = get_registry().entry("learner", p.names["learner"]).factory
    if n_genes and not getattr(factory, "development_genes", False):
        evolving = [e.name for e in get_registry().entries()
                    if e.kind == "learner" and getattr(e.factory, "development_genes", False)]
        raise ConfigError(f"development={p.names['development']}: learner={p.names['learner']} does not evolve "
                          f"development genes; use learner={' or '.join(evolving) or '(none registered evolves them)'}")
    return factory


def development_genes(development, candidates) -> np.ndarray | None:
    """The candidates' development genes [P, n] in [0, 1], checked against the development's."""
    if not development.genes:
        return None
    genes = candidates.genes
    if genes is None or np.shape(genes) != (candidates.size, len(development.genes)):
        raise RuntimeError(f"the learner's candidates carry development genes of shape "
                           f"{None if genes is None else list(np.shape(genes))}; the development needs "
                           f"[{candidates.size}, {len(development.genes)}] ({', '.join(development.genes)})")
    return genes


def history_row(g: int, stage: float, grown: tuple[str, float], result, best_ever: float, evaluations: int,
                wall: float) -> dict:
    """One generation's row of history.csv (fitness statistics over the population).

    ``grown`` is the morphology's growth quantity: its column and its value at ``stage``.
    """
    fit = result.fitness
    return {
        "generation": g, "stage": stage, grown[0]: float(grown[1]),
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

