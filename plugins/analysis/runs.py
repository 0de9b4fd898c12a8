"""Find the runs of a sweep (or read them back from ``runs.csv``) and tell complete from not.

A sweep directory is what Hydra's multirun writes: ``<sweep>/multirun.yaml`` plus one job
directory per job (``<sweep>/<job num>/``) holding ``.hydra/`` and the run's files. A run is

- ``complete``: ``summary.json`` exists and ``history.csv`` has ``generations`` rows;
- ``incomplete``: some rows, but no summary or fewer rows than ``generations``;
- ``missing``: a job of the sweep's design with no rows at all (no directory, crashed before
  its first generation, still queued ...).

Only complete runs enter the statistics; the others are listed in the report. Several
sources (sweep directories or runs.csv files) load as one study; each run keeps the setup it
was configured with, from which ``variants.py`` tells its variant.
"""
from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from morphdev.config import ConfigError
from morphdev.rundir import history_fields

from . import variants

# history.csv's columns in the paper's study: its robots' growth quantity is the leg length.
HISTORY_FIELDS = history_fields("leg_length_m")

# The paper's morphologies by leg count, for run directories written without Hydra's choices.
_BY_LEGS = {4: "quadruped", 6: "hexapod", 8: "octopod"}
RUN_FIELDS = ["morph", "until", "seed", "run", "status", "generations_expected"]


@dataclass
class Run:
    """One run of the design and its history rows (floats)."""

    morph: str
    until: int
    seed: int
    run: str  # the job directory, relative to the sweep directory
    status: str  # complete, incomplete or missing
    generations_expected: int
    rows: list[dict] = field(default_factory=list)
    variant: dict[str, str] = field(default_factory=dict)  # {variant key: value}, set by variants.assign
    setup: object = field(default=None, repr=False, compare=False)  # a variants.RunSetup or TableSetup

    @property
    def complete(self) -> bool:
        return self.status == "complete"

    @property
    def variant_label(self) -> str:
        """``learner=multineat, sim.servo=pd``; empty in a study without variant keys."""
        return variants.label(self.variant)

    def column(self, name: str) -> list[float]:
        return [r[name] for r in self.rows]

    def why(self) -> str:
        """Why a run is not complete, in words."""
        if self.status == "missing":
            return "no history (job never ran or failed before its first generation)"
        if self.status == "incomplete":
            return f"{len(self.rows)} of {self.generations_expected} generations, no summary.json"
        return ""


def _yaml(path: Path):
    with open(path) as fh:
        return yaml.safe_load(fh)


def _morph_name(choices: dict, config: dict) -> str:
    name = (choices or {}).get("morph")
    if name:
        return str(name)
    legs = (config.get("morph") or {}).get("legs")
    return _BY_LEGS.get(legs, f"legged{legs}")


def _until(config: dict) -> int:
    growth = config.get("growth") or {}
    if growth.get("name") == "none":
        return 0
    return int(growth.get("until", 0))


#: Columns every history row must have as numbers for the analysis to use it.
REQUIRED_COLUMNS = ("generation", "best")


def _read_history(path: Path) -> list[dict]:
    """The numeric cells of each row; a row without a number in a required column (a line
    of garbage, a half-written row) is refused in one line naming the file and the row."""
    if not path.exists():
        return []
    with open(path, newline="") as fh:
        rows = []
        for line, row in enumerate(csv.DictReader(fh), start=2):
            values = {k: v for k, v in ((k, _number(v)) for k, v in row.items() if k is not None) if v is not None}
            missing = [c for c in REQUIRED_COLUMNS if c not in values]
            if missing:
                raise ConfigError(f"{path}: line {line} has no number in {', '.join(missing)}; "
                                  "the file is damaged: remove that line (or the run) and analyze again")
            rows.append(values)
        return rows


def _number(text):
    # a learner may add its own history columns; the analysis reads numbers only
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def load_run_dir(job: Path, sweep: Path) -> Run:
    """One job directory (it holds ``.hydra/config.yaml``)."""
    config = _yaml(job / ".hydra" / "config.yaml") or {}
    hydra_file = job / ".hydra" / "hydra.yaml"
    choices = {}
    if hydra_file.exists():
        choices = ((_yaml(hydra_file) or {}).get("hydra", {}).get("runtime", {}) or {}).get("choices", {}) or {}
    overrides_file = job / ".hydra" / "overrides.yaml"
    overrides = variants.override_items(_yaml(overrides_file) if overrides_file.exists() else [])
    rows = _read_history(job / "history.csv")
    expected = int(config.get("generations", len(rows)))
    if not rows:
        status = "missing"
    elif (job / "summary.json").exists() and len(rows) >= expected:
        status = "complete"
    else:
        status = "incomplete"
    return Run(_morph_name(choices, config), _until(config), int(config.get("seed", 0)),
               str(job.relative_to(sweep)) if job != sweep else ".", status, expected, rows,
               setup=variants.RunSetup(config, choices, overrides))


def _expected_jobs(sweep: Path) -> list[tuple[str, dict]]:
    """The design's jobs, as (job num, {morph, until, seed, generations, setup}), from ``multirun.yaml``.

    Hydra's BasicSweeper expands ``hydra.sweeper.params`` plus the command line's sweep
    overrides in a fixed order, and job ``i`` runs in ``<sweep>/<i>``: expanding them the
    same way tells which jobs of the design never wrote anything.
    """
    path = sweep / "multirun.yaml"
    if not path.exists():
        return []
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    cfg = _yaml(path) or {}
    hydra = cfg.get("hydra", {})
    params = hydra.get("sweeper", {}).get("params") or {}
    if str(hydra.get("sweep", {}).get("subdir", "${hydra.job.num}")) != "${hydra.job.num}":
        return []  # job directories named otherwise: cannot match jobs to directories
    overrides = [f"{k}={v}" for k, v in params.items()] + list(hydra.get("overrides", {}).get("task") or [])
    parsed = OverridesParser.create().parse_overrides(overrides)
    jobs = []
    for batch in BasicSweeper.split_arguments(parsed, None):
        for job in batch:
            jobs.append(job)
    base_choices = hydra.get("runtime", {}).get("choices", {}) or {}
    base_choice = base_choices.get("morph")
    base = {k: v for k, v in cfg.items() if k != "hydra"}
    out = []
    for num, job in enumerate(jobs):
        values = {k: v for k, v in variants.override_items(job).items() if v is not None}
        growth = values.get("growth", (cfg.get("growth") or {}).get("name"))
        until = 0 if growth == "none" else int(values.get("growth.until", (cfg.get("growth") or {}).get("until", 0)))
        out.append((str(num), {
            "morph": values.get("morph", base_choice or _morph_name({}, cfg)),
            "until": until,
            "seed": int(values.get("seed", cfg.get("seed", 0))),
            "generations": int(values.get("generations", cfg.get("generations", 0))),
            "setup": variants.RunSetup(base, base_choices, values, pending=True),
        }))
    return out


# Beside runs.csv: the report's notes on the runs' configs, which runs.csv does not hold.
CONFIG_NOTES = "config_notes.json"


@dataclass
class Study:
    """The runs of one or more sources, their variant keys, what the report should note, and
    the setup every run shares (``variants.setup``)."""

    runs: list[Run]
    keys: list[str]
    notes: list[str]
    setup: dict = field(default_factory=dict)


def load_study(sources, by=(), ignore=variants.DEFAULT_IGNORE, reference: int = 0, fill=None) -> Study:
    """The runs of ``sources`` (a path or a list: sweep directories, folders of sweeps, runs.csv
    files) with every run's variant set (see ``variants.py``); ``fill`` (key -> value) gives
    the runs whose source does not record a key their value for it.

    With several sources a run's ``run`` is its directory relative to the sources' common
    folder (``<date>/<time>/<job>``), so that runs of different sweeps never share a name.
    Two complete runs of the same morphology, variant, setting and seed are an error: pooled,
    they would count one experiment twice.
    """
    sources = [Path(sources)] if isinstance(sources, (str, Path)) else [Path(s) for s in sources]
    sources = list({s.resolve(): s for s in sources}.values())
    for s in sources:
        if not s.exists():
            raise ConfigError(f"{s}: no such file or directory")
    folders = [s.resolve().parent if s.is_file() else s.resolve() for s in sources]
    for a in folders:
        for b in folders:
            if a != b and a.is_relative_to(b):
                raise ConfigError(f"{a} is inside {b}: give one of them (a folder's sweeps are all found)")
    common = Path(os.path.commonpath(folders)) if len(sources) > 1 else None
    runs: list[Run] = []
    for source, folder in zip(sources, folders):
        mine = find_source_runs(source)
        if common is not None:
            prefix = folder.relative_to(common).as_posix()
            for run in mine:
                run.run = prefix if run.run == "." else f"{prefix}/{run.run}"
        runs += mine
    keys, notes = variants.assign(runs, by, ignore, reference, fill)
    # A runs.csv holds no configs: the notes drawn from them come from the file beside it,
    # named after it when other sources share the report (its counts are its own study's).
    for source, folder in zip(sources, folders):
        kept = source.parent / CONFIG_NOTES if source.is_file() else None
        if kept is not None and kept.exists():
            where = f"{(folder / source.name).relative_to(common).as_posix()}: " if common is not None else ""
            notes += [where + n for n in json.loads(kept.read_text()) if where + n not in notes]
    _no_twins(runs)
    runs, finished_elsewhere = _finished_elsewhere(runs)
    return Study(runs, keys, notes + finished_elsewhere, variants.setup(runs, keys, reference))


def _finished_elsewhere(runs: list[Run]) -> tuple[list[Run], list[str]]:
    """Drop the unfinished runs that another source holds complete (a design split over two
    sweeps, the second finishing what the first left): each counts once, as the complete run."""
    def cell(r: Run) -> tuple:
        return r.morph, r.variant_label, r.until, r.seed

    done = {cell(r) for r in runs if r.complete}
    kept: list[Run] = []
    gone: list[Run] = []
    for r in runs:
        (gone if not r.complete and cell(r) in done else kept).append(r)
    if not gone:
        return runs, []
    names = ", ".join(r.run for r in gone)
    return kept, [
        f"{len(gone)} runs not finished in their sweep are complete in another source and count once, as the "
        f"complete run: {names}"]


def _no_twins(runs: list[Run]) -> None:
    seen: dict[tuple, str] = {}
    for run in runs:
        if not run.complete:
            continue
        key = (run.morph, run.variant_label, run.until, run.seed)
        if key in seen:
            what = f"{run.morph} {run.variant_label + ' ' if run.variant_label else ''}G={run.until} seed {run.seed}"
            raise ConfigError(f"runs {seen[key]} and {run.run} are both {what}: analyze one of them, "
                              "or tell them apart with --by KEY")
        seen[key] = run.run


def find_runs(sweep, by=(), ignore=variants.DEFAULT_IGNORE, reference: int = 0, fill=None) -> list[Run]:
    """Every run below ``sweep`` (a sweep directory, a run directory, a folder of sweeps, a
    runs.csv, or a list of these), each with its variant set."""
    return load_study(sweep, by, ignore, reference, fill).runs


def find_source_runs(sweep: Path) -> list[Run]:
    """The runs of one source, named relative to it; variants not assigned yet."""
    sweep = Path(sweep)
    if not sweep.exists():
        raise ConfigError(f"{sweep}: no such file or directory")
    if sweep.is_file():
        return read_runs_csv(sweep)
    jobs = sorted({p.parent.parent for p in sweep.rglob(".hydra/config.yaml")}, key=_natural)
    runs = [load_run_dir(job, sweep) for job in jobs]
    seen = {r.run for r in runs}
    for sweep_dir in sorted({p.parent for p in sweep.rglob("multirun.yaml")}):
        for num, job in _expected_jobs(sweep_dir):
            rel = str((sweep_dir / num).relative_to(sweep))
            if rel not in seen:
                runs.append(Run(job["morph"], job["until"], job["seed"], rel, "missing", job["generations"],
                                setup=job["setup"]))
    if not runs:
        raise ConfigError(f"{sweep}: holds no morphdev runs (no */.hydra/config.yaml below it, no runs.csv given)")
    return runs


def _natural(path: Path) -> list:
    return [int(p) if p.isdigit() else p for p in path.parts]


def write_runs_csv(runs: list[Run], path: Path, keys: list[str] | None = None, setup: dict | None = None,
                   extra: list[str] | None = None) -> None:
    """Every run's history rows beside its morph/variant/until/seed; a run without rows gets one empty row.

    The history's columns are the core's, a development's (``dev_*``) and ``extra`` (more of
    the runs' history columns an analysis compares, e.g. a QD learner's ``qd_score``).

    The variant columns (``keys``; default: those of the first run) sit between ``morph`` and
    ``until``: that is how :func:`read_runs_csv` tells them from the history's columns. The
    setup columns (``setup``: the keys every run has with the same value, the engine among
    them) sit between ``generations_expected`` and the history's first column, ``generation``.
    """
    keys = list(runs[0].variant) if keys is None and runs else list(keys or [])
    setup = dict(setup or {})
    from .development import columns as development_columns

    history = HISTORY_FIELDS + development_columns(runs)  # a development's columns, when its runs have them
    history += [c for c in extra or [] if c not in history]
    clash = set(keys) & set(RUN_FIELDS + history)
    if clash:
        raise ConfigError(f"variant key {', '.join(sorted(clash))} is also a runs.csv column; leave it out (--by)")
    setup = {k: v for k, v in setup.items() if k not in set(RUN_FIELDS + history + keys)}
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=RUN_FIELDS[:1] + keys + RUN_FIELDS[1:] + list(setup) + history)
        writer.writeheader()
        for run in runs:
            head = {"morph": run.morph, **{k: run.variant.get(k, variants.NONE) for k in keys}, "until": run.until,
                    "seed": run.seed, "run": run.run, "status": run.status,
                    "generations_expected": run.generations_expected, **setup}
            for row in run.rows or [{}]:
                writer.writerow({**head, **{k: _fmt(row.get(k)) for k in history}})


def _fmt(value):
    if value is None:
        return ""
    if float(value).is_integer() and abs(value) < 2**53:
        return int(value)
    return repr(float(value))


def read_runs_csv(path: Path) -> list[Run]:
    """The runs written by :func:`write_runs_csv` (the committed form of a study).

    A file written before variants existed has no columns between ``morph`` and ``until``:
    its runs have no variant columns; one written before the setup columns has none between
    ``generations_expected`` and ``generation``.
    """
    runs: dict[str, Run] = {}
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        if not reader.fieldnames or not set(RUN_FIELDS) <= set(reader.fieldnames):
            raise ConfigError(f"{path}: not a runs.csv (needs columns {', '.join(RUN_FIELDS)})")
        names = list(reader.fieldnames)
        start, stop = names.index("morph") + 1, names.index("until")
        keys = names[start:stop]
        after = names.index("generations_expected") + 1
        constants = names[after:names.index("generation")] if "generation" in names[after:] else []
        # the history's columns: from `generation` on (the core's, a development's, any extra ones)
        history = names[names.index("generation"):] if "generation" in names else HISTORY_FIELDS
        for row in reader:
            run = runs.get(row["run"])
            if run is None:
                run = runs[row["run"]] = Run(row["morph"], int(row["until"]), int(row["seed"]), row["run"],
                                             row["status"], int(row["generations_expected"]))
                run.setup = variants.TableSetup({k: row[k] for k in keys}, run.generations_expected,
                                                {k: row[k] for k in constants})
            values = {k: float(row[k]) for k in history if row.get(k) not in (None, "")}
            if values:
                run.rows.append(values)
    if not runs:
        raise ConfigError(f"{path}: holds no runs")
    return list(runs.values())
