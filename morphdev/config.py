"""Typed configs with their allowed ranges, and the one-line errors for bad values.

Every plugin describes its settings as a dataclass; each field's range lives beside it
(``bounded(...)``). Hydra composes plain YAML; :func:`validate_section` merges a composed
section into its dataclass with OmegaConf (types) and then checks the ranges, raising
:class:`ConfigError` whose message names the key, the value and what is allowed.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from .episode import FITNESSES, EpisodeConfig


class ConfigError(ValueError):
    """A bad config value; ``str(err)`` is the one line shown to the user."""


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
        raise ConfigError(_omegaconf_line(err, prefix)) from None
    check_ranges(obj, prefix)
    return obj


def _omegaconf_line(err: OmegaConfBaseException, prefix: str) -> str:
    key = getattr(err, "full_key", None) or ""
    full = f"{prefix}.{key}" if prefix and key else (key or prefix)
    msg = str(err).splitlines()[0]
    if "not in struct" in msg or "Key '" in msg and "not" in msg:
        return f"{full}: unknown key ({msg})"
    return f"{full}: {msg}"


@dataclass
class RunConfig:
    """The top-level keys of a run (the groups are validated by their plugins' schemas)."""

    generations: int = bounded(300, ge=1, help="generations to run")
    seed: int = bounded(0, ge=0, help="seed of every random generator of the run")
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)
    progress: bool = bounded(True, help="print one line per generation")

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
        if ep.input_time not in ("step", "seconds"):
            raise ConfigError(f"episode.input_time={ep.input_time}: choose one of: step, seconds")
        if ep.fitness not in FITNESSES:
            raise ConfigError(f"episode.fitness={ep.fitness}: choose one of: {', '.join(FITNESSES)}")
