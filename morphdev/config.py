"""Typed configs with their allowed ranges, and the one-line errors for bad values.

Every plugin describes its settings as a dataclass; each field's range lives beside it
(``bounded(...)``). The registry stores each dataclass with Hydra's ConfigStore, and option
files extend it, so Hydra checks the types while it composes. :func:`validate_section` is the
one validation pass after that: it merges a section into its dataclass with OmegaConf (the
types again, for sections built outside Hydra, e.g. ``registry.build`` with a plain dict) and
then checks the ranges, raising :class:`ConfigError` whose message names the key, the value
and what is allowed.
"""
from __future__ import annotations

import dataclasses
import difflib
from dataclasses import dataclass, field
from typing import Any

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from .episode import FALL_WHEN, FALLS, FITNESSES, EpisodeConfig


class ConfigError(ValueError):
    """A bad config value; ``str(err)`` is the one line shown to the user."""


class FixedValue(ConfigError):
    """A key the chosen option fixes (a range with ``ge == le``): it cannot be set to ``value``.

    The command line turns it into advice naming the options where the key can be set.
    """

    def __init__(self, key: str, value: Any, fixed: Any, help: str = ""):
        self.key, self.value, self.fixed, self.help = key, value, fixed, help
        super().__init__(f"{key}={value}: this option fixes it at {fixed}" + (f" ({help})" if help else ""))


# EpisodeConfig (morphdev/episode.py) documents its fields in comments; --help shows these.
EPISODE_HELP = {
    "control_steps": "control steps per episode (the controller sets new targets at each)",
    "control_dt": "seconds per control step (a whole multiple of physics_dt)",
    "physics_dt": "physics step (s)",
    "input_amplitude": "amplitude A of the sine input A sin(f t)",
    "input_frequency": "frequency f of the sine input",
    "input_time": "step: t is the control-step index (the authors' code); seconds: t in seconds",
    "bias": "the constant second input",
    "fitness": "head_x: the head's final x (m, its start included); forward: +x displacement (m); "
               "distance: horizontal distance (m)",
    "unstable_fitness": "fitness of an episode whose physics blew up (below any reachable score)",
    "max_travel": "a body farther than this from its start (m) counts as blown up",
    "preroll_steps": "physics steps at zero targets before the first control step (the authors' episode: 10, "
                     "one 50 ms V-REP simulation step); their displacement counts in the fitness",
    "fall": "none: a fall changes nothing (the paper); end: a fallen episode is scored where its front point was at "
            "the fall; zero: it scores 0",
    "fall_when": "what counts as a fall, checked at the start and after every control step: tilt (the root's up "
                 "axis past fall_angle), touch (the root's box within fall_height of the ground), tilt_or_touch",
    "fall_angle": "episode.fall: the root's tilt from vertical (degrees) that counts as a fall",
    "fall_height": "episode.fall: the root box's lowest corner this close to the ground (m) counts as a fall",
}


def close_match(name: str, candidates) -> str | None:
    """The candidate most like ``name`` (a likely typo), or None."""
    found = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return found[0] if found else None


def bounded(default: Any, *, ge=None, gt=None, le=None, lt=None, choices=None, help: str = ""):
    """A dataclass field with a range: ``ge``/``gt``/``le``/``lt`` bounds or ``choices``.

    Mutable defaults (lists) are wrapped in a default factory (Python 3.11 dataclasses).
    """
    meta = {"ge": ge, "gt": gt, "le": le, "lt": lt, "choices": choices, "help": help}
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda d=default: type(d)(d), metadata=meta)
    return field(default=default, metadata=meta)


def _check_value(key: str, value: Any, meta: dict) -> None:
    items = value if isinstance(value, (list, tuple)) else [value]
    if meta.get("ge") is not None and meta.get("ge") == meta.get("le") and any(v != meta["ge"] for v in items):
        raise FixedValue(key, value, meta["ge"], meta.get("help", ""))
    for v in items:
        if meta.get("choices") is not None and v not in meta["choices"]:
            allowed = ", ".join(map(str, meta["choices"]))
            raise ConfigError(f"{key}={value}: not allowed; choose one of: {allowed}")
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        for op, bound, text in (
            ("ge", meta.get("ge"), ">="),
            ("gt", meta.get("gt"), ">"),
            ("le", meta.get("le"), "<="),
            ("lt", meta.get("lt"), "<"),
        ):
            if bound is None:
                continue
            ok = {"ge": v >= bound, "gt": v > bound, "le": v <= bound, "lt": v < bound}[op]
            if not ok:
                raise ConfigError(f"{key}={value}: must be {_range_text(meta)}")


def _range_text(meta: dict) -> str:
    parts = []
    for op, text in (("ge", ">="), ("gt", ">"), ("le", "<="), ("lt", "<")):
        if meta.get(op) is not None:
            parts.append(f"{text} {meta[op]}")
    return " and ".join(parts)


def check_ranges(obj: Any, prefix: str) -> None:
    """Check every ``bounded`` field of a dataclass instance, recursively."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        key = f"{prefix}.{f.name}" if prefix else f.name
        if dataclasses.is_dataclass(value):
            check_ranges(value, key)
        elif f.metadata:
            _check_value(key, value, f.metadata)
    post = getattr(obj, "check", None)
    if callable(post):
        post(prefix)


def validate_section(schema: type, section: Any, prefix: str) -> Any:
    """Merge a composed config section into ``schema`` and check it: a schema instance.

    Raises ConfigError (one line) on unknown keys, wrong types or values out of range.
    """
    base = OmegaConf.structured(schema)
    try:
        if isinstance(section, DictConfig):
            section = OmegaConf.to_container(section, resolve=True)
        merged = OmegaConf.merge(base, section or {})
        obj = OmegaConf.to_object(merged)
    except OmegaConfBaseException as err:
        raise ConfigError(_omegaconf_line(err, prefix, schema)) from None
    check_ranges(obj, prefix)
    return obj


def schema_keys(schema: type, prefix: str = "") -> list[str]:
    """Every key of a schema dataclass, dotted, nested dataclasses included."""
    keys = []
    for f in dataclasses.fields(schema):
        key = f"{prefix}.{f.name}" if prefix else f.name
        default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
        keys.extend(schema_keys(type(default), key) if dataclasses.is_dataclass(default) else [key])
    return keys


def _omegaconf_line(err: OmegaConfBaseException, prefix: str, schema: type) -> str:
    key = getattr(err, "full_key", None) or ""
    full = f"{prefix}.{key}" if prefix and key else (key or prefix)
    msg = str(err).splitlines()[0]
    if "not in struct" in msg or "Key '" in msg and "not" in msg:
        known = schema_keys(schema, prefix)
        guess = close_match(full, known)
        hint = f"did you mean {guess}?" if guess else f"known: {', '.join(k.removeprefix(prefix + '.') for k in known)}"
        return f"{full}: unknown key; {hint}"
    return f"{full}: {msg}"


def key_help(schema: type, prefix: str = "", values: Any = None) -> list[tuple[str, Any, str, str]]:
    """``(key, value, allowed, help)`` for every key of ``schema``; ``values`` (an instance)
    gives the current values, else the defaults. Nested dataclasses are listed key by key."""
    rows = []
    for f in dataclasses.fields(schema):
        key = f"{prefix}.{f.name}" if prefix else f.name
        if values is not None:
            value = getattr(values, f.name)
        else:
            value = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
        if dataclasses.is_dataclass(value):
            rows.extend(key_help(type(value), key, value))
            continue
        meta = f.metadata or {}
        text = meta.get("help") or (EPISODE_HELP.get(f.name, "") if prefix == "episode" else "")
        if meta.get("choices") is not None:
            allowed = ", ".join(map(str, meta["choices"]))
        elif meta.get("ge") is not None and meta.get("ge") == meta.get("le"):
            allowed = "fixed"
        else:
            allowed = _range_text(meta)
        rows.append((key, value, allowed, text))
    return rows


@dataclass
class RunConfig:
    """The top-level keys of a run (the groups are validated by their plugins' schemas)."""

    generations: int = bounded(300, ge=1, help="generations to run")
    seed: int = bounded(0, ge=0, help="seed of every random generator of the run")
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)
    progress: bool = bounded(True, help="show the progress: a bar on a terminal, else one line per generation")
    individuals: bool = bounded(True, help="write individuals.parquet: every individual of every generation "
                                           "(ids, parents, species, fitness, genome)")

    def check(self, prefix: str) -> None:
        ep = self.episode
        for key, value in (("control_steps", ep.control_steps), ("control_dt", ep.control_dt),
                           ("physics_dt", ep.physics_dt)):
            if value <= 0:
                raise ConfigError(f"episode.{key}={value}: must be > 0")
        ratio = ep.control_dt / ep.physics_dt
        if abs(ratio - round(ratio)) > 1e-9:
            raise ConfigError(
                f"episode.control_dt={ep.control_dt}: must be a whole multiple of episode.physics_dt={ep.physics_dt}"
            )
        if ep.preroll_steps < 0:
            raise ConfigError(f"episode.preroll_steps={ep.preroll_steps}: must be >= 0")
        if ep.input_time not in ("step", "seconds"):
            raise ConfigError(f"episode.input_time={ep.input_time}: choose one of: step, seconds")
        if ep.fitness not in FITNESSES:
            raise ConfigError(f"episode.fitness={ep.fitness}: choose one of: {', '.join(FITNESSES)}")
        if ep.fall not in FALLS:
            raise ConfigError(f"episode.fall={ep.fall}: choose one of: {', '.join(FALLS)}")
        if ep.fall_when not in FALL_WHEN:
            raise ConfigError(f"episode.fall_when={ep.fall_when}: choose one of: {', '.join(FALL_WHEN)}")
        if not 0 < ep.fall_angle <= 180:
            raise ConfigError(f"episode.fall_angle={ep.fall_angle}: must be > 0 and <= 180 (degrees)")
        if ep.fall_height < 0:
            raise ConfigError(f"episode.fall_height={ep.fall_height}: must be >= 0 (m)")
