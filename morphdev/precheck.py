"""Compose and validate a command line's config before any work starts.

Hydra composes the config from the plugins' schemas and option files; errors of composition
(unknown option of a group, unknown key, a value of the wrong type, bad override syntax) and
of validation (ranges) become one line on stderr naming the key, the value and what to do
(the closest key to a typo, the options where a key can be set), and exit code 2.
``HYDRA_FULL_ERROR=1`` re-raises with the traceback. :func:`precheck` then lets
:mod:`morphdev.resume` choose, lock and check the run's directory.
"""
from __future__ import annotations

from .config import ConfigError, FixedValue, close_match
from .exits import fail
from .plugins import GROUP_KINDS, SCHEMA_GROUP, get_registry
from .resume import check_writable, guard_run_dir, run_dir_for, run_dir_given, sweep_dir_for

# The package of the primary config (conf/config.yaml, the presets).
CONFIG_MODULE = "morphdev_conf"
# Flags after which Hydra prints something instead of running: nothing to pre-check (but
# --cfg, which prints the config a run would get, and so validates it first).
_INFO_FLAGS = {"--help", "-h", "--hydra-help", "--cfg", "-c", "--info", "-i", "--shell-completion", "-sc",
               "--version", "--resolve", "-p", "--package"}
_MULTIRUN_FLAGS = {"--multirun", "-m"}
# Hydra's modes, of which a command line takes one (Hydra raises a traceback for two).
_MODE_FLAGS = {"--run": "--run", "-r": "--run", "--multirun": "--multirun", "-m": "--multirun",
               "--cfg": "--cfg", "-c": "--cfg", "--info": "--info", "-i": "--info",
               "--shell-completion": "--shell-completion", "-sc": "--shell-completion"}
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


def precheck(argv: list[str], fresh: bool = False) -> tuple[list[str], str | None]:
    """Compose and validate the command line's config; exit with one line on bad input.

    Also picks the directory (docs/concepts.md, "Resuming"): a single run without a
    ``hydra.run.dir`` of its own continues the newest unfinished run of the same command, a
    sweep the newest unfinished sweep; ``fresh`` (``resume=new``) never continues one.
    Returns ``argv`` with the chosen directory added, and the sweep directory of a sweep
    (None for a single run). ``--cfg`` validates and returns; the other informational flags
    return at once.
    """
    modes = sorted({_MODE_FLAGS[a.split("=")[0]] for a in argv if a.split("=")[0] in _MODE_FLAGS})
    if len(modes) > 1:
        fail(f"{' and '.join(modes)}: one at a time (Hydra runs, sweeps, prints the config or its info "
             "in one command); to see a sweep's config, give --cfg job without --multirun")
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
            swept = [ov.input_line for ov in parsed if ov.is_sweep_override()]
            if swept and not sweeping and not info:
                cfg = _compose(compose, single, parsed, loader)
                if "MULTIRUN" not in str(cfg.hydra.get("mode")):  # a preset may be a sweep by itself
                    fail(f"{swept[0]}: several values are a sweep; add -m to run one job per value "
                         f"(python -m morphdev -m {' '.join(overrides)})")
            cfg = _compose(compose, single if sweeping else overrides, parsed, loader)
            sweeping = sweeping or "MULTIRUN" in str(cfg.hydra.get("mode"))
            if sweeping:  # every job validates its own config before it starts
                return (argv, None) if info else sweep_dir_for(argv, cfg, parsed, loader, fresh)
            _validate(compose, cfg, overrides, loader)
            if info:
                return argv, None
            given = run_dir_given(cfg, parsed)
            run_dir, argv = run_dir_for(argv, cfg, parsed, fresh)
            check_writable(run_dir)
            guard_run_dir(run_dir, cfg, given)
            return argv, None
    finally:
        GlobalHydra.instance().clear()


def _compose(compose, overrides: list[str], parsed, loader):
    """The composed config; a composition error is one line (an unknown key names its closest match)."""
    try:
        return compose(config_name="config", overrides=overrides, return_hydra_config=True)
    except Exception as err:
        fail(composition_error(err, compose, parsed, loader))


def composition_error(err: Exception, compose, parsed, loader) -> str:
    """Hydra's composition error ``err`` as the one line every command prints: an option its
    group lacks lists the group's options, a misspelt key names its closest match."""
    return _composition_line(err) or _unknown_key_line(compose, parsed, loader) or _first_line(err)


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
    group, _, leaf = err.key.partition(".")
    chosen = choices.get(group, "?")
    rest = [o for o in overrides if o.split("=", 1)[0].lstrip("+") != group]
    others = []
    for option in loader.get_group_options(group) if group in GROUP_KINDS else []:
        if option == chosen:
            continue
        try:
            cfg = compose(config_name="config", overrides=[*rest, f"{group}={option}"])
            get_registry().config(GROUP_KINDS[group], cfg[group].name, cfg[group], group)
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


def _first_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return " ".join(line.strip() for line in text[:1]) or type(err).__name__
