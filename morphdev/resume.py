"""Which directory a command runs in, chosen before Hydra writes anything.

The same command continues its newest unfinished run (or sweep) unless ``resume=new`` is
given or ``hydra.run.dir`` is set; ``resume=<run dir>`` continues that directory with its
saved overrides (docs/concepts.md, "Resuming"). An existing run directory is locked for
this process and its files checked, and a directory that cannot be written is refused,
each with one line and an exit code of :mod:`morphdev.exits`.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .config import ConfigError
from .exits import EXIT_BUSY, fail


def split_fresh(argv: list[str]) -> tuple[list[str], bool]:
    """Take ``resume=new`` (start a fresh run even where an unfinished one would continue) out of ``argv``."""
    rest = [a for a in argv if a != "resume=new"]
    return rest, len(rest) != len(argv)


def resume_overrides(argv: list[str]) -> list[str]:
    """``resume=<run dir>``: the saved overrides of that run, in that directory.

    Any other override given beside ``resume=`` is appended (e.g. more ``generations``).
    """
    given = [a for a in argv if a.startswith("resume=")]
    if not given:
        return argv
    path = given[-1].split("=", 1)[1]
    run_dir = Path(path).expanduser()
    saved = run_dir / ".hydra" / "overrides.yaml"
    if not run_dir.is_dir():
        fail(f"resume={path}: no such run directory (resume=new starts a fresh run)")
    try:
        import yaml

        overrides = yaml.safe_load(saved.read_text()) or []
    except (OSError, ValueError) as err:
        fail(f"resume={path}: cannot read {saved} ({type(err).__name__}); is it a morphdev run directory?")
    if not isinstance(overrides, list):
        fail(f"resume={path}: {saved} is not a list of overrides")
    rest = [a for a in argv if not a.startswith("resume=")]
    overrides = [o for o in overrides if not o.startswith("hydra.run.dir=")]
    return [*overrides, *own_preset_values(run_dir, overrides, rest), *rest, f"hydra.run.dir={run_dir.resolve()}"]


def own_preset_values(run_dir: Path, saved: list[str], rest: list[str]) -> list[str]:
    """Overrides that keep a preset run's own value of each key the preset set later
    (``checkpoint.EARLIER_VALUES``): its saved overrides alone would give it the preset's new
    value, another config than its checkpoint's. None for a run without a preset, nor for a key
    given on the command line."""
    from .checkpoint import own_values

    if not any(o.lstrip("+").startswith("experiment=") for o in saved):
        return []
    given = {o.lstrip("+~").split("=", 1)[0] for o in rest}
    return [f"{k}={v}" for k, v in own_values(run_dir).items() if k not in given]


def _raw(cfg, node: str) -> str:
    """The value of ``hydra.<node>.dir`` as written, interpolations unresolved."""
    from omegaconf import OmegaConf

    return str(OmegaConf.to_container(cfg.hydra[node], resolve=False).get("dir", ""))


def _pattern_root(raw: str) -> tuple[Path, int] | None:
    """A directory pattern new for every command (``${now:...}`` in it): where its directories
    live and how deep, e.g. ``outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}`` -> (outputs, 2)."""
    if "${now:" not in raw:
        return None
    head = raw.partition("${")[0]
    root = head.rsplit("/", 1)[0] if "/" in head else ""
    return Path(root or "."), raw[len(root):].strip("/").count("/") + 1


def unused_dir(path: str) -> str:
    """``path``, or ``path_1``, ``path_2`` ... if it exists, created now (mkdir is atomic: two commands
    started in the same second, which the default patterns name alike, get a directory each)."""
    candidate, n = path, 0
    while True:
        try:
            Path(candidate).parent.mkdir(parents=True, exist_ok=True)
            Path(candidate).mkdir()
            return candidate
        except FileExistsError:
            n += 1
            candidate = f"{path}_{n}"
        except OSError:  # not writable: check_writable says so, in one line
            return candidate


def _set_here(parsed, key: str) -> bool:
    return any(ov.key_or_group == key for ov in parsed)


def run_dir_given(cfg, parsed) -> bool:
    """Whether the single run's directory is fixed (``hydra.run.dir``, on the command line or
    in a preset) rather than a new one per command (a ``${now:...}`` pattern)."""
    return _set_here(parsed, "hydra.run.dir") or _pattern_root(_raw(cfg, "run")) is None


def run_dir_for(argv: list[str], cfg, parsed, fresh: bool) -> tuple[str, list[str]]:
    """The single run's directory, and ``argv`` with it fixed (Hydra would evaluate a pattern again)."""
    from . import checkpoint

    run_dir = str(cfg.hydra.run.dir)
    where = None if run_dir_given(cfg, parsed) else _pattern_root(_raw(cfg, "run"))
    if where is None:
        if fresh and (Path(run_dir) / checkpoint.FILE).exists():
            fail(f"resume=new: {run_dir} holds a run already; choose another hydra.run.dir, "
                 "or leave out resume=new to continue it")
        return run_dir, argv
    fp = checkpoint.fingerprint(_task_config(cfg))
    found = None if fresh else checkpoint.find_unfinished(*where, fp, int(cfg.generations))
    if found is None:
        hint = None if fresh else unfinished_elsewhere(where, fp, int(cfg.generations))
        if hint:
            print(hint, flush=True)
        # Hydra evaluates ${now:...} again when the run starts: fixed here, so that the run
        # goes where it was checked, and not into another command's directory of the same second.
        run_dir = unused_dir(run_dir)
        return run_dir, [*argv, f"hydra.run.dir={run_dir}"]
    path, saved = found
    g = saved["generation"]
    print(f"morphdev: continuing the unfinished run of this command in {path} (generations 0-{g} of "
          f"{cfg.generations} saved); resume=new starts a fresh one", flush=True)
    return str(path), [*argv, f"hydra.run.dir={path}"]


def unfinished_elsewhere(where: tuple[Path, int], fp: str, generations: int) -> str | None:
    """The note for an unfinished run of the same config that this command does not continue
    (``where``: the root of this command's run directories and their depth): one there with
    other ``generations``, or one started from another directory (:mod:`morphdev.runindex`),
    and how to continue it; None when there is none."""
    from . import checkpoint, runindex

    root, depth = where
    here = Path(root).resolve()
    candidates = []
    other = checkpoint.find_unfinished(root, depth, fp, None)
    if other is not None:
        candidates.append((other[0], checkpoint.configured_generations(other[0])))
    for entry in runindex.unfinished(fp):
        if not entry["dir"].is_relative_to(here):
            candidates.append((entry["dir"], entry["generations"]))
    for run, wanted in candidates:
        try:
            data = checkpoint.load(run)
        except ConfigError:
            continue
        if data is None or data.get("learner") is None:
            continue
        where = ("started from another directory" if not Path(run).resolve().is_relative_to(here)
                 else f"with generations={wanted}")
        more = f" generations={generations}" if wanted != generations else ""
        return (f"morphdev: note: an unfinished run of this config is in {Path(run).resolve()} ({where}; generations "
                f"0-{data['generation']} of {wanted} saved); this command starts a new run; to continue that one "
                f"instead: python -m morphdev resume={Path(run).resolve()}{more}")
    return None


def _task_config(cfg) -> dict:
    """The config a run gets (without ``hydra``), resolved: what its fingerprint is made of."""
    from omegaconf import OmegaConf

    return {k: OmegaConf.to_container(v, resolve=True) if OmegaConf.is_config(v) else v
            for k, v in cfg.items() if k != "hydra"}


def sweep_dir_for(argv: list[str], cfg, parsed, loader, fresh: bool) -> tuple[list[str], str | None]:
    """A sweep's directory, fixed in ``argv`` (so its end can name it): the newest unfinished
    sweep of the same command if there is one (Hydra's basic sweeper, default job
    subdirectories), else the new directory Hydra would make."""
    from omegaconf import OmegaConf

    from . import rundir

    try:
        sweep_dir = str(cfg.hydra.sweep.dir)
    except Exception:  # a pattern that needs the job's runtime values: leave it to Hydra
        return argv, None
    where = None if _set_here(parsed, "hydra.sweep.dir") else _pattern_root(_raw(cfg, "sweep"))
    if where is None:
        return argv, sweep_dir
    # Which job is in which directory is known only for the basic sweeper's jobs in its
    # default subdirectories (0, 1, ...); other sweeps continue with a fixed hydra.sweep.dir.
    basic = "BasicSweeper" in str(cfg.hydra.sweeper.get("_target_", ""))
    numbered = OmegaConf.to_container(cfg.hydra.sweep, resolve=False).get("subdir") == "${hydra.job.num}"
    found = None
    if not fresh and basic and numbered:
        task = [ov.input_line for ov in parsed if not ov.is_hydra_override()]
        jobs = _sweep_jobs(cfg, task, loader)
        found = rundir.find_unfinished_sweep(*where, task, jobs) if jobs else None
    if found is None:
        sweep_dir = unused_dir(sweep_dir)
        return [*argv, f"hydra.sweep.dir={sweep_dir}"], sweep_dir
    path, done = found
    print(f"morphdev: continuing the unfinished sweep of this command in {path} ({done} of {jobs} runs "
          "finished); resume=new starts a fresh one", flush=True)
    return [*argv, f"hydra.sweep.dir={path}"], str(path)


def _sweep_jobs(cfg, task: list[str], loader) -> int:
    """How many jobs Hydra's basic sweeper makes of the sweep's params and ``task`` overrides."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    params = cfg.hydra.sweeper.get("params") or {}
    lines = [f"{k}={v}" for k, v in params.items()] + task
    try:
        parsed = OverridesParser.create(config_loader=loader).parse_overrides(lines)
        return len(BasicSweeper.split_arguments(parsed, None)[0])
    except Exception:
        return 0


#: How to run beside a busy directory, by where it came from (``RunDirBusy.advised``).
BUSY_CHOSEN = "start a fresh run beside it: the same command with resume=new"
BUSY_GIVEN = "run elsewhere: give another hydra.run.dir"
BUSY_SWEEP = "run the sweep elsewhere: give another hydra.sweep.dir"


def guard_run_dir(run_dir: str, cfg, given: bool = True) -> None:
    """An existing run directory: take its lock for this process and check its files.

    Before Hydra writes ``.hydra/`` or its log there: a second writer, a corrupt file or a
    checkpoint of another config is refused (one line) with the directory as it was; a busy
    directory's line says how to run beside it (``given``: the directory came from
    ``hydra.run.dir``, where ``resume=new`` is refused, else the command chose it). A sweep's
    jobs skip this; each locks and checks its own directory when it starts.
    """
    from . import checkpoint, rundir

    path = Path(run_dir).expanduser()
    if not path.is_dir():
        return
    try:
        rundir.lock(path)
    except rundir.RunDirBusy as err:
        fail(err.advised(BUSY_GIVEN if given else BUSY_CHOSEN), EXIT_BUSY)
    try:
        checkpoint.inspect(path, checkpoint.fingerprint(_task_config(cfg)))
    except ConfigError as err:
        fail(str(err))


def check_writable(run_dir: str) -> None:
    """Refuse an output directory that cannot be created or written, before any work."""
    path = Path(run_dir).expanduser().absolute()
    ancestor = path
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if ancestor.exists() and not ancestor.is_dir():
        fail(f"hydra.run.dir={run_dir}: {ancestor} is a file, not a directory")
    try:
        probe = tempfile.mkdtemp(prefix=".morphdev-probe-", dir=ancestor)
        os.rmdir(probe)
    except OSError as err:
        fail(f"hydra.run.dir={run_dir}: cannot write there ({err.strerror or err})")
