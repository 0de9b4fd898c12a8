"""Turn the command line into a validated plan before any work starts.

Hydra composes the config; errors of composition (unknown option of a group, unknown key,
bad override syntax) and of validation (types, ranges) become one line on stderr naming the
key, the value and what is allowed, and exit code 2. ``HYDRA_FULL_ERROR=1`` re-raises with
the traceback. An existing run directory is locked and its files checked here too, before
Hydra writes into it.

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

from .config import ConfigError

EXIT_BAD_INPUT = 2
EXIT_WRITE_FAILED = 74  # sysexits.h EX_IOERR
EXIT_BUSY = 75  # sysexits.h EX_TEMPFAIL: try again once the other process has ended
CONFIG_MODULE = "morphdev_conf"
# Flags after which Hydra prints something instead of running: nothing to pre-check.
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
    """Add every plugin's config directory to Hydra's search path (hook morphdev_config_dirs).

    The directories go in through a Hydra ``SearchPathPlugin`` registered in this process, not
    through a ``hydra.searchpath=`` override: Hydra 1.3.8 ignores a command-line search path
    when it lists groups (``--help``, the option check of :func:`precheck`), and the override
    would be saved in the run's ``overrides.yaml``. A user's own ``hydra.searchpath`` still
    adds to these. Returns ``argv`` unchanged.
    """
    from .registry import config_dirs

    dirs = [d if "://" in d else f"file://{d}" for d in config_dirs()]
    if dirs:
        _register_searchpath_plugin(dirs)
    return argv


def _register_searchpath_plugin(dirs: list[str]) -> None:
    from hydra.core.config_search_path import ConfigSearchPath
    from hydra.core.plugins import Plugins
    from hydra.plugins.search_path_plugin import SearchPathPlugin

    class MorphdevPluginConfigs(SearchPathPlugin):
        def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
            for d in dirs:
                search_path.append(provider="morphdev plugins", path=d)

    Plugins.instance().register(MorphdevPluginConfigs)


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
        fail(f"resume={path}: no such run directory")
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


def precheck(argv: list[str]) -> None:
    """Compose and validate a single run's config; exit with one line on bad input."""
    if any(a in _INFO_FLAGS or a.split("=")[0] in _INFO_FLAGS for a in argv):
        return
    if any(a in _MULTIRUN_FLAGS for a in argv):
        return  # sweeps: every job validates its own config before it starts
    overrides = [a for a in argv if not a.startswith("-")]
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from .experiment import plan

    GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
            loader = GlobalHydra.instance().config_loader()
            try:
                parsed = OverridesParser.create().parse_overrides(overrides)
            except Exception as err:
                fail(f"bad override: {_first_line(err)}")
            groups = set(loader.list_groups(""))
            for ov in parsed:
                key = ov.key_or_group
                if key in groups and not ov.is_delete() and ov.value() is not None:
                    value = ov.value()
                    options = loader.get_group_options(key)
                    if isinstance(value, str) and value not in options:
                        fail(f"{key}={value}: unknown option; known: {', '.join(options)}")
            try:
                cfg = compose(config_name="config", overrides=overrides, return_hydra_config=True)
            except Exception as err:
                fail(_first_line(err))
            try:
                plan(cfg)
            except ConfigError as err:
                fail(str(err))
            check_writable(str(cfg.hydra.run.dir))
            guard_run_dir(str(cfg.hydra.run.dir), cfg)
    finally:
        GlobalHydra.instance().clear()


def guard_run_dir(run_dir: str, cfg) -> None:
    """An existing run directory: take its lock for this process and check its files.

    Before Hydra writes ``.hydra/`` or its log there: a second writer, a corrupt file or a
    checkpoint of another config is refused (one line) with the directory as it was. A sweep's
    jobs skip this; each locks and checks its own directory when it starts.
    """
    from omegaconf import OmegaConf

    from . import checkpoint, rundir

    path = Path(run_dir).expanduser()
    if not path.is_dir():
        return
    try:
        rundir.lock(path)
    except rundir.RunDirBusy as err:
        fail(str(err), EXIT_BUSY)
    config = {k: OmegaConf.to_container(v, resolve=True) if OmegaConf.is_config(v) else v
              for k, v in cfg.items() if k != "hydra"}
    try:
        checkpoint.inspect(path, checkpoint.fingerprint(config))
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
