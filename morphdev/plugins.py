"""The plugins: the pluggy manager that loads the ``morphdev`` entry points, and the registry
of their factories by kind and name. ``python -m morphdev.plugins`` lists them (:func:`main`).

Registering a factory with its schema dataclass also stores the schema with Hydra's
``ConfigStore`` as ``schema/<group>/<name>`` (:func:`schema_node`), so that an option file
extends it and lists only what differs::

    defaults:
      - /schema/morph/legged@_here_
      - _self_
    legs: 6

Hydra then type-checks the option's keys and every override of them while it composes.
:func:`use_plugin_configs` puts the plugins' option directories (hook
``morphdev_config_dirs``) on Hydra's search path, built-ins and third parties alike.

Environment variables (as datasette does):
- ``MORPHDEV_TRACE_PLUGINS=1`` logs to stderr which plugins loaded and which hooks ran.
- ``MORPHDEV_PLUGINS=a,b`` loads only the entry points named a and b.
"""
from __future__ import annotations

import dataclasses
import os
import sys
import warnings
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any, Callable

import pluggy

from . import hookspecs
from .config import ConfigError, validate_section

KINDS = ("morphology", "growth", "development", "simulator", "learner", "evaluator", "analyzer", "recorder",
         "descriptor", "tracker")
# The config group that picks a part of each kind, in a run's order; ``record`` may be
# ``false`` (no recorder) and ``tracker`` absent (``tracker=none``, the default). The analyzer
# has none: ``python -m morphdev.analyze`` configures it.
GROUP_KINDS = {"sim": "simulator", "morph": "morphology", "growth": "growth", "development": "development",
               "learner": "learner",
               "evaluator": "evaluator", "record": "recorder", "tracker": "tracker"}
# Kinds configured inside another part's section, by a config group nested in its group:
# a learner's behaviour descriptor is ``learner/descriptor=<option>`` (keys learner.descriptor.*).
NESTED_GROUPS = {"descriptor": "learner/descriptor"}
_GROUP_OF = {**{kind: group for group, kind in GROUP_KINDS.items()}, **NESTED_GROUPS}
# ConfigStore group under which the schemas are stored: ``schema/morph/legged``. A group of
# its own, so that a config group's options stay exactly its option files.
SCHEMA_GROUP = "schema"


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
        """Register ``factory`` under ``kind``/``name`` with its schema dataclass ``config``.

        Storing the schema in Hydra's ConfigStore (``schema/<group>/<name>``) lets option files
        extend it; a name registered again replaces the stored schema too.
        """
        if kind not in KINDS:
            raise ValueError(f"unknown kind {kind!r}; known kinds: {', '.join(KINDS)}")
        self._entries[(kind, name)] = Entry(kind, name, factory, config, self._plugin, self._distribution)
        if config is not None and kind in _GROUP_OF:
            from hydra.core.config_store import ConfigStore

            ConfigStore.instance().store(group=f"{SCHEMA_GROUP}/{_GROUP_OF[kind]}", name=name,
                                         node=schema_node(config, name), provider=self._distribution)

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


def schema_node(schema: type, name: str) -> type:
    """The node stored for a schema: its fields after one more, ``name``, defaulting to the
    registered name (so an option file extending it needs no ``name:`` line, and a composed
    section starts with the name of the part it builds)."""
    fields = [("name", str, dataclasses.field(default=name))]
    for f in dataclasses.fields(schema):
        fields.append((f.name, f.type, dataclasses.field(default=f.default, default_factory=f.default_factory,
                                                          metadata=f.metadata)))
    # The schema's module resolves its string annotations (``from __future__ import annotations``).
    return dataclasses.make_dataclass(schema.__name__, fields, namespace={"__module__": schema.__module__})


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


_SEARCH_PATH_PLUGIN: type | None = None


def use_plugin_configs() -> None:
    """Let every Hydra composition of this process see the plugins' configs.

    Registers (once) a Hydra ``SearchPathPlugin`` that, whenever Hydra builds its search path
    (``hydra.main``, ``initialize_config_module``, ``--help``), builds the registry, which stores
    every schema in the ConfigStore, and appends each plugin's config directory. A search-path
    plugin rather than a ``hydra.searchpath=`` override: Hydra 1.3 ignores a command-line
    search path when it lists a group's options (``--help``, the unknown-option error), and the
    override would be saved in the run's ``overrides.yaml``. A user's own ``hydra.searchpath``
    still adds to these.
    """
    global _SEARCH_PATH_PLUGIN
    if _SEARCH_PATH_PLUGIN is not None:
        return
    from hydra.core.config_search_path import ConfigSearchPath
    from hydra.core.plugins import Plugins
    from hydra.plugins.search_path_plugin import SearchPathPlugin

    class MorphdevPluginConfigs(SearchPathPlugin):
        """The option directories of morphdev's plugins (hook ``morphdev_config_dirs``)."""

        def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
            get_registry()  # the schemas, in the ConfigStore before anything is composed
            for d in config_dirs():
                search_path.append(provider="morphdev plugins", path=d if "://" in d else f"file://{d}")

    Plugins.instance().register(MorphdevPluginConfigs)
    _SEARCH_PATH_PLUGIN = MorphdevPluginConfigs


def main() -> int:
    """``python -m morphdev.plugins``: every registered factory by kind and name, the plugin and
    distribution that provide it, and on stderr every plugin that failed to load."""
    registry = get_registry()
    rows = [(e.kind, e.name, e.plugin, e.distribution) for e in registry.entries()]
    header = ("kind", "name", "plugin", "distribution")
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(4)]
    for r in [header, *rows]:
        print("  ".join(str(v).ljust(w) for v, w in zip(r, widths)).rstrip())
    failed = {**get_plugin_manager().failed, **registry.failed}
    for name, why in failed.items():
        print(f"failed to load: {name}: {why}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
