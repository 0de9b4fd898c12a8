"""Turn the command line into a validated plan before any work starts.

Hydra composes the config from the plugins' schemas and option files; errors of composition
(unknown option of a group, unknown key, a value of the wrong type, bad override syntax) and
of validation (ranges) become one line on stderr naming the key, the value and what to do (the closest key to a typo, the options where a key can be
set), and exit code 2. ``HYDRA_FULL_ERROR=1`` re-raises with the traceback.

The run's directory is chosen here: the same command continues its newest unfinished run
(or sweep) unless ``resume=new`` is given or ``hydra.run.dir`` is set. An existing run
directory is locked and its files checked here too, before Hydra writes into it.

Exit codes of ``python -m morphdev`` (docs/concepts.md, "Reliability"):

====  =====================================================================================
0     the run finished (or had finished already)
2     bad input: a config value, or a run file that is corrupt or of another config/format
74    a write failed (disk full, quota, I/O error); the last finished generation is saved
75    the run directory is in use by another morphdev process (its pid is named)
130   stopped by Ctrl-C (SIGINT) after the last finished generation
143   stopped by SIGTERM (a cluster's time limit, ``kill``) after the last finished generation
====  =====================================================================================
"""
from __future__ import annotations

import os
import signal
import sys
import tempfile
from pathlib import Path

from .config import ConfigError, FixedValue, close_match
from .plugins import SCHEMA_GROUP

EXIT_BAD_INPUT = 2
EXIT_WRITE_FAILED = 74  # sysexits.h EX_IOERR
EXIT_BUSY = 75  # sysexits.h EX_TEMPFAIL: try again once the other process has ended
CONFIG_MODULE = "morphdev_conf"
# Flags after which Hydra prints something instead of running: nothing to pre-check (but
# --cfg, which prints the config a run would get, and so validates it first).
_INFO_FLAGS = {"--help", "-h", "--hydra-help", "--cfg", "-c", "--info", "-i", "--shell-completion", "-sc",
               "--version", "--resolve", "-p", "--package"}
_MULTIRUN_FLAGS = {"--multirun", "-m"}


def fail(message: str, code: int = EXIT_BAD_INPUT) -> None:
    """Print one line and exit with ``code`` (traceback with HYDRA_FULL_ERROR=1)."""
    if os.environ.get("HYDRA_FULL_ERROR") == "1" and sys.exc_info()[0] is not None:
        raise
    print(f"morphdev: error: {message}", file=sys.stderr)
    raise SystemExit(code)


class Stopped(KeyboardInterrupt):
    """Raised by the SIGTERM handler: stop like Ctrl-C, but exit with 128 + the signal's number."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def stop_on_signals() -> None:
    """SIGTERM (a cluster's time limit or preemption, ``kill``) stops the run like Ctrl-C."""
    def handler(signum, frame):
        raise Stopped(signum)

    signal.signal(signal.SIGTERM, handler)


def stop_reason(stop: KeyboardInterrupt) -> str:
    """``interrupted`` for Ctrl-C, ``stopped by SIGTERM`` for a :class:`Stopped`."""
    return f"stopped by {signal.Signals(stop.signum).name}" if isinstance(stop, Stopped) else "interrupted"


def exit_code(stop: KeyboardInterrupt) -> int:
    """The shell's convention, 128 + the signal's number: 130 for Ctrl-C, 143 for SIGTERM."""
    return 128 + (stop.signum if isinstance(stop, Stopped) else signal.SIGINT)


def searchpath_override(argv: list[str]) -> list[str]:
    """Let Hydra see every plugin's configs: their schemas and option directories
    (:func:`morphdev.plugins.use_plugin_configs`). Returns ``argv`` unchanged."""
    from .plugins import use_plugin_configs

    use_plugin_configs()
    return argv


# Hydra's flags that take a value as the next argument (``--cfg job``).
_VALUE_FLAGS = {"--cfg", "-c", "--package", "-p", "--config-path", "-cp", "--config-name", "-cn",
                "--config-dir", "-cd", "--experimental-rerun", "--shell-completion", "-sc"}


def task_overrides(argv: list[str]) -> list[str]:
    """The overrides of a command line: its arguments without Hydra's flags and their values."""
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a.startswith("-"):
            skip = a in _VALUE_FLAGS
        else:
            out.append(a)
    return out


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
    return [*overrides, *rest, f"hydra.run.dir={run_dir.resolve()}"]


def precheck(argv: list[str], fresh: bool = False) -> tuple[list[str], str | None]:
    """Compose and validate the command line's config; exit with one line on bad input.

    Also picks the directory (docs/concepts.md, "Resuming"): a single run without a
    ``hydra.run.dir`` of its own continues the newest unfinished run of the same command, a
    sweep the newest unfinished sweep; ``fresh`` (``resume=new``) never continues one.
    Returns ``argv`` with the chosen directory added, and the sweep directory of a sweep
    (None for a single run). ``--cfg`` validates and returns; the other informational flags
    return at once.
    """
    info = [a for a in argv if a in _INFO_FLAGS or a.split("=")[0] in _INFO_FLAGS]
    if info and not any(a.split("=")[0] in ("--cfg", "-c") for a in info):
        return argv, None
    overrides = task_overrides(argv)
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.override_parser.overrides_parser import OverridesParser

    GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
            loader = GlobalHydra.instance().config_loader()
            try:
                parsed = OverridesParser.create().parse_overrides(overrides)
            except Exception as err:
                fail(f"bad override: {_first_line(err)}")
            sweeping = any(a in _MULTIRUN_FLAGS for a in argv)
            single = [ov.input_line for ov in parsed if not ov.is_sweep_override()]
            cfg = _compose(compose, single if sweeping else overrides, parsed, loader)
            sweeping = sweeping or "MULTIRUN" in str(cfg.hydra.get("mode"))
            if sweeping:  # every job validates its own config before it starts
                return (argv, None) if info else _sweep_dir(argv, cfg, parsed, loader, fresh)
            _validate(compose, cfg, overrides, loader)
            if info:
                return argv, None
            run_dir, argv = _run_dir(argv, cfg, parsed, fresh)
            check_writable(run_dir)
            guard_run_dir(run_dir, cfg)
            return argv, None
    finally:
        GlobalHydra.instance().clear()


def _compose(compose, overrides: list[str], parsed, loader):
    """The composed config; a composition error is one line (an unknown key names its closest match)."""
    try:
        return compose(config_name="config", overrides=overrides, return_hydra_config=True)
    except Exception as err:
        fail(_composition_line(err) or _unknown_key_line(compose, parsed, loader) or _first_line(err))


def _composition_line(err: Exception) -> str | None:
    """Hydra's own refusals as one line: an option its group lacks (Hydra lists the group's
    options), a value of the wrong type for its schema (Hydra type-checks while it composes)."""
    from hydra.errors import MissingConfigException
    from omegaconf.errors import ValidationError

    if isinstance(err, MissingConfigException) and err.missing_cfg_file:
        group, _, option = err.missing_cfg_file.rpartition("/")
        if group.split("/")[0] == SCHEMA_GROUP:  # an option file extends a schema no plugin registered
            where = str(err).partition("In '")[2].partition("'")[0] or "an option"
            return (f"{where}: extends the schema {err.missing_cfg_file}, which no loaded plugin registers "
                    "(python -m morphdev.plugins lists the plugins and any that failed to load)")
        return f"{group}={option}: unknown option; known: {', '.join(err.options or []) or 'none'}"
    cause = err.__cause__
    if isinstance(cause, ValidationError) and getattr(cause, "full_key", None):
        if "is not Optional" in str(cause):
            return f"{cause.full_key}=null: not allowed; the key needs a value"
        return f"{cause.full_key}: {_first_line(cause)}"
    return None


def _unknown_key_line(compose, parsed, loader) -> str | None:
    """The first ``key=value`` whose key the composed config lacks, with its closest match
    (or, with none close, the keys there are)."""
    from omegaconf import OmegaConf

    groups = set(loader.list_groups(""))
    keys = [ov for ov in parsed if not ov.is_hydra_override() and ov.key_or_group not in groups
            and not (ov.is_add() or ov.is_delete() or ov.is_force_add())]
    rest = [ov.input_line for ov in parsed if ov not in keys]
    try:
        base = compose(config_name="config", overrides=rest, return_hydra_config=True)
    except Exception:
        return None
    choices = _choices(base)
    for ov in keys:
        path = ov.key_or_group.split(".")
        node, where = base, []
        for part in path:
            known = [k for k in node.keys() if k != "hydra"] if OmegaConf.is_dict(node) else []
            if part not in known:
                here = ".".join(where)
                label = (f"{here}={choices[here]}" if here in choices else here) or "the top level"
                head = f"{ov.input_line}: {label} has no key {part!r}"
                guess = close_match(part, known)
                if guess is not None:
                    return f"{head}; did you mean {'.'.join([*where, guess, *path[len(where) + 1:]])}?"
                return f"{head}; its keys: {', '.join(map(str, known))}"
            node, where = node[part], [*where, part]
    return None


def _choices(cfg) -> dict[str, str]:
    """The option chosen for each config group (``morph: octopod``), Hydra's own left out."""
    return {k: str(v) for k, v in cfg.hydra.runtime.choices.items() if not k.startswith("hydra")}


def _validate(compose, cfg, overrides: list[str], loader) -> None:
    """plan() the config; a key the chosen option fixes names the options where it can be set."""
    from .experiment import plan

    try:
        plan(cfg)
    except FixedValue as err:
        fail(_fixed_line(err, _choices(cfg), compose, overrides, loader))
    except ConfigError as err:
        fail(str(err))


def _fixed_line(err: FixedValue, choices: dict, compose, overrides: list[str], loader) -> str:
    """``growth.until=60: growth=none has no until to set (...); use growth=linear growth.until=60``."""
    from .experiment import GROUPS
    from .plugins import get_registry

    group, _, leaf = err.key.partition(".")
    chosen = choices.get(group, "?")
    rest = [o for o in overrides if o.split("=", 1)[0].lstrip("+") != group]
    others = []
    for option in loader.get_group_options(group) if group in GROUPS else []:
        if option == chosen:
            continue
        try:
            cfg = compose(config_name="config", overrides=[*rest, f"{group}={option}"])
            get_registry().config(GROUPS[group], cfg[group].name, cfg[group], group)
        except Exception:
            continue  # this option has no such key, or refuses the value too
        others.append(option)
    why = f" ({err.help})" if err.help else f" (always {err.fixed})"
    line = f"{err.key}={err.value}: {group}={chosen} has no {leaf} to set{why}"
    if others:
        line += f"; use {group}={others[0]} {err.key}={err.value}"
        if len(others) > 1:
            line += f" (or {', '.join(f'{group}={o}' for o in others[1:])})"
    return line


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


def _run_dir(argv: list[str], cfg, parsed, fresh: bool) -> tuple[str, list[str]]:
    """The single run's directory, and ``argv`` with it fixed (Hydra would evaluate a pattern again)."""
    from . import checkpoint

    run_dir = str(cfg.hydra.run.dir)
    where = None if _set_here(parsed, "hydra.run.dir") else _pattern_root(_raw(cfg, "run"))
    if where is None:
        if fresh and (Path(run_dir) / checkpoint.FILE).exists():
            fail(f"resume=new: {run_dir} holds a run already; choose another hydra.run.dir, "
                 "or leave out resume=new to continue it")
        return run_dir, argv
    found = None if fresh else checkpoint.find_unfinished(
        *where, checkpoint.fingerprint(_task_config(cfg)), int(cfg.generations))
    if found is None:
        # Hydra evaluates ${now:...} again when the run starts: fixed here, so that the run
        # goes where it was checked, and not into another command's directory of the same second.
        run_dir = unused_dir(run_dir)
        return run_dir, [*argv, f"hydra.run.dir={run_dir}"]
    path, saved = found
    g = saved["generation"]
    print(f"morphdev: continuing the unfinished run of this command in {path} (generations 0-{g} of "
          f"{cfg.generations} saved); resume=new starts a fresh one", flush=True)
    return str(path), [*argv, f"hydra.run.dir={path}"]


def _task_config(cfg) -> dict:
    """The config a run gets (without ``hydra``), resolved: what its fingerprint is made of."""
    from omegaconf import OmegaConf

    return {k: OmegaConf.to_container(v, resolve=True) if OmegaConf.is_config(v) else v
            for k, v in cfg.items() if k != "hydra"}


def _sweep_dir(argv: list[str], cfg, parsed, loader, fresh: bool) -> tuple[list[str], str | None]:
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


def guard_run_dir(run_dir: str, cfg) -> None:
    """An existing run directory: take its lock for this process and check its files.

    Before Hydra writes ``.hydra/`` or its log there: a second writer, a corrupt file or a
    checkpoint of another config is refused (one line) with the directory as it was. A sweep's
    jobs skip this; each locks and checks its own directory when it starts.
    """
    from . import checkpoint, rundir

    path = Path(run_dir).expanduser()
    if not path.is_dir():
        return
    try:
        rundir.lock(path)
    except rundir.RunDirBusy as err:
        fail(str(err), EXIT_BUSY)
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


def _first_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return " ".join(line.strip() for line in text[:1]) or type(err).__name__
