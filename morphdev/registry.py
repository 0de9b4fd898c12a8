"""The plugin manager: loads the ``morphdev`` entry points and holds factories by kind and name.

Environment variables (as datasette does):
- ``MORPHDEV_TRACE_PLUGINS=1`` logs to stderr which plugins loaded and which hooks ran.
- ``MORPHDEV_PLUGINS=a,b`` loads only the entry points named a and b.
"""
from __future__ import annotations

import os
import sys
import warnings
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any, Callable

import pluggy

from . import hookspecs
from .config import ConfigError, validate_section

KINDS = ("morphology", "growth", "simulator", "learner", "evaluator", "analyzer", "recorder")


class UnknownNameError(ConfigError):
    """A name that no plugin registered for its kind."""


@dataclass
class Entry:
    kind: str
    name: str
    factory: Callable[..., Any]
    config: type | None
    plugin: str
    distribution: str


class Registry:
    """Factories by (kind, name), each with its config schema and the plugin that added it."""

    KINDS = KINDS

    def __init__(self) -> None:
        self._entries: dict[tuple[str, str], Entry] = {}
        self._plugin = "?"
        self._distribution = "?"
        self.failed: dict[str, str] = {}

    def add(self, kind: str, name: str, factory: Callable[..., Any], config: type | None = None) -> None:
        """Register ``factory`` under ``kind``/``name`` with its schema dataclass ``config``."""
        if kind not in KINDS:
            raise ValueError(f"unknown kind {kind!r}; known kinds: {', '.join(KINDS)}")
        self._entries[(kind, name)] = Entry(kind, name, factory, config, self._plugin, self._distribution)

    def names(self, kind: str) -> list[str]:
        return sorted(n for k, n in self._entries if k == kind)

    def entries(self) -> list[Entry]:
        return sorted(self._entries.values(), key=lambda e: (e.kind, e.name))

    def entry(self, kind: str, name: str, key: str | None = None) -> Entry:
        try:
            return self._entries[(kind, name)]
        except KeyError:
            known = ", ".join(self.names(kind)) or "none"
            label = key or kind
            raise UnknownNameError(f"{label}={name}: unknown {kind}; known: {known}") from None

    def config(self, kind: str, name: str, section: Any, prefix: str) -> Any:
        """Validate ``section`` against the schema of ``kind``/``name`` (without ``name``)."""
        entry = self.entry(kind, name, key=f"{prefix}.name")
        if entry.config is None:
            return section
        data = dict(section or {})
        data.pop("name", None)
        return validate_section(entry.config, data, prefix)

    def build(self, kind: str, name: str, section: Any = None, prefix: str | None = None, **kwargs) -> Any:
        """Validate the config section and call the factory: ``factory(config, **kwargs)``."""
        cfg = self.config(kind, name, section, prefix or kind)
        return self.entry(kind, name).factory(cfg, **kwargs)


def _trace(msg: str) -> None:
    if os.environ.get("MORPHDEV_TRACE_PLUGINS"):
        print(f"[morphdev plugins] {msg}", file=sys.stderr)


def plugin_manager() -> pluggy.PluginManager:
    """A pluggy manager with every loadable ``morphdev`` entry point registered.

    A plugin that fails to import is reported in a warning naming it; the others load.
    """
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    allow = os.environ.get("MORPHDEV_PLUGINS")
    allowed = {n.strip() for n in allow.split(",")} if allow else None
    pm.failed = {}
    pm.distributions = {}
    for ep in entry_points(group=hookspecs.PROJECT):
        if allowed is not None and ep.name not in allowed:
            _trace(f"skipped {ep.name} (not in MORPHDEV_PLUGINS)")
            continue
        if pm.has_plugin(ep.name):
            continue  # the same distribution seen twice on sys.path
        try:
            module = ep.load()
        except Exception as err:  # a broken plugin must not take the others down
            pm.failed[ep.name] = f"{type(err).__name__}: {err}"
            warnings.warn(f"morphdev plugin {ep.name!r} ({ep.value}) failed to load: {err}", stacklevel=2)
            continue
        pm.register(module, name=ep.name)
        pm.distributions[ep.name] = ep.dist.name if ep.dist else "?"
        _trace(f"loaded {ep.name} from {pm.distributions[ep.name]} ({ep.value})")
    if os.environ.get("MORPHDEV_TRACE_PLUGINS"):
        pm.trace.root.setwriter(lambda m: print(f"[morphdev hooks] {m}", end="", file=sys.stderr))
        pm.enable_tracing()
    return pm


_REGISTRY: Registry | None = None
_PM: pluggy.PluginManager | None = None


def get_plugin_manager() -> pluggy.PluginManager:
    global _PM
    if _PM is None:
        _PM = plugin_manager()
    return _PM


def get_registry(refresh: bool = False) -> Registry:
    """The process-wide registry, built from the entry points on first use."""
    global _REGISTRY, _PM
    if _REGISTRY is None or refresh:
        if refresh:
            _PM = None
        pm = get_plugin_manager()
        reg = Registry()
        reg.failed = dict(pm.failed)
        # Call each plugin's hook on its own so that entries are attributed to their plugin
        # and one failing plugin is reported without stopping the others.
        for impl in pm.hook.morphdev_register.get_hookimpls():
            reg._plugin = impl.plugin_name
            reg._distribution = pm.distributions.get(impl.plugin_name, "?")
            try:
                impl.function(registry=reg)
                _trace(f"{impl.plugin_name}: morphdev_register ran")
            except Exception as err:
                reg.failed[impl.plugin_name] = f"{type(err).__name__}: {err}"
                warnings.warn(f"morphdev plugin {impl.plugin_name!r} failed to register: {err}", stacklevel=2)
        _REGISTRY = reg
    return _REGISTRY


def config_dirs() -> list[str]:
    """Every plugin's Hydra config directory (hook ``morphdev_config_dirs``)."""
    dirs: list[str] = []
    for result in get_plugin_manager().hook.morphdev_config_dirs():
        dirs.extend(str(d) for d in (result or []))
    return dirs
