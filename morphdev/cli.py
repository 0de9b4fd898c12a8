"""Turn the command line into a validated plan before any work starts.

Hydra composes the config; errors of composition (unknown option of a group, unknown key,
bad override syntax) and of validation (types, ranges) become one line on stderr naming the
key, the value and what is allowed, and exit code 2. ``HYDRA_FULL_ERROR=1`` re-raises with
the traceback.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

from .config import ConfigError

EXIT_BAD_INPUT = 2
CONFIG_MODULE = "morphdev_conf"
# Flags after which Hydra prints something instead of running: nothing to pre-check.
_INFO_FLAGS = {"--help", "-h", "--hydra-help", "--cfg", "-c", "--info", "-i", "--shell-completion", "-sc",
               "--version", "--resolve", "-p", "--package"}
_MULTIRUN_FLAGS = {"--multirun", "-m"}


def fail(message: str) -> None:
    """Print one line and exit with the bad-input code (traceback with HYDRA_FULL_ERROR=1)."""
    if os.environ.get("HYDRA_FULL_ERROR") == "1" and sys.exc_info()[0] is not None:
        raise
    print(f"morphdev: error: {message}", file=sys.stderr)
    raise SystemExit(EXIT_BAD_INPUT)


def searchpath_override(argv: list[str]) -> list[str]:
    """Add every plugin's config directory to Hydra's search path (hook morphdev_config_dirs)."""
    from .registry import config_dirs

    dirs = [d if "://" in d else f"file://{d}" for d in config_dirs()]
    if not dirs:
        return argv
    user = [a for a in argv if a.startswith("hydra.searchpath=")]
    if user:
        return argv  # the user's own search path wins; they can include ours explicitly
    return [*argv, "hydra.searchpath=[" + ",".join(dirs) + "]"]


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
            user = [o for o in overrides if not o.startswith(("hydra.", "hydra/", "+hydra", "~hydra"))]
            try:
                cfg = compose(config_name="config", overrides=user)
            except Exception as err:
                fail(_first_line(err))
            try:
                plan(cfg)
            except ConfigError as err:
                fail(str(err))
    finally:
        GlobalHydra.instance().clear()


def _first_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return " ".join(line.strip() for line in text[:1]) or type(err).__name__
