"""Generate the reference sections of the docs from the code, so they cannot drift.

Used as an MkDocs hook (``hooks:`` in mkdocs.yml): while the site is built, the markers

    <!-- morphdev:config-reference -->     every config group, option and key
    <!-- morphdev:hook-reference -->       every hookspec and plugin interface

in a page's Markdown are replaced by text generated from the schema dataclasses (their
``bounded`` ranges and help texts), the options the plugins ship (as Hydra composes them) and the docstrings of
``morphdev/hookspecs.py`` and the interface classes. ``python docs/gen_reference.py config``
(or ``hooks``) prints a section.

A key without a help text, or a built-in plugin that fails to load, is reported as an MkDocs
warning: ``mkdocs build --strict`` (tests/test_docs.py) then fails.
"""
from __future__ import annotations

import dataclasses
import inspect
import logging
import re
import sys
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
MARKERS = {"<!-- morphdev:config-reference -->": "config", "<!-- morphdev:hook-reference -->": "hooks"}
# Config groups of conf/ and the registry kind each one names (experiment.GROUPS + record).
GROUP_KINDS = {"sim": "simulator", "morph": "morphology", "growth": "growth", "learner": "learner",
               "evaluator": "evaluator", "record": "recorder"}
# EpisodeConfig's fields carry comments, not ``bounded`` help: their text lives here, and a
# field missing from this table is reported (so a new field cannot go undocumented).
EPISODE_HELP = {
    "control_steps": "control steps per episode (the controller sets new targets at each)",
    "control_dt": "seconds per control step (a whole multiple of physics_dt)",
    "physics_dt": "physics step (s)",
    "input_amplitude": "amplitude A of the sine input A sin(f t)",
    "input_frequency": "frequency f of the sine input",
    "input_time": "step: t is the control-step index (the authors' code); seconds: t in seconds (the paper's text)",
    "bias": "the constant second input",
    "fitness": "forward: +x displacement of the front point; distance: its horizontal distance",
    "unstable_fitness": "fitness of an episode whose physics blew up (below any reachable score)",
    "max_travel": "a body farther than this from its start (m) counts as blown up",
}
INTERFACES = ("morphdev.morphology:Morphology", "morphdev.growth:GrowthSchedule",
              "morphdev.simulator:Simulator", "morphdev.learner:Learner", "morphdev.learner:Candidates",
              "morphdev.evaluator:Evaluator", "morphdev.analyzer:Analyzer", "morphdev.recorder:Recorder",
              "morphdev.registry:Registry")

log = logging.getLogger("mkdocs.plugins.morphdev")
_problems: list[str] = []


def _problem(msg: str) -> None:
    _problems.append(msg)
    log.warning(msg)


# --- configuration --------------------------------------------------------------------------

def _default(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
        return f.default_factory()  # type: ignore[misc]
    return "(required)"


def _allowed(meta: dict) -> str:
    if meta.get("choices") is not None:
        return " \\| ".join(f"`{c}`" for c in meta["choices"])
    parts = [f"{sym} {meta[op]}" for op, sym in (("ge", "≥"), ("gt", ">"), ("le", "≤"), ("lt", "<"))
             if meta.get(op) is not None]
    return ", ".join(parts)


def _type(f: dataclasses.Field) -> str:
    return f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))


def _cell(value: Any) -> str:
    text = yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()
    return f"`{text}`".replace("|", "\\|")


def _rows(schema: type, prefix: str, help_table: dict | None = None) -> list[str]:
    rows = []
    for f in dataclasses.fields(schema):
        key = f"{prefix}.{f.name}" if prefix else f.name
        default = _default(f)
        if dataclasses.is_dataclass(default):
            sub_help = EPISODE_HELP if f.name == "episode" else None
            rows.extend(_rows(type(default), key, sub_help))
            continue
        text = (f.metadata or {}).get("help") or (help_table or {}).get(f.name, "")
        if not text:
            _problem(f"config reference: {schema.__module__}.{schema.__name__}.{f.name} has no help text")
        rows.append(f"| `{key}` | {_type(f)} | {_cell(default)} | {_allowed(f.metadata or {})} | {text} |")
    return rows


def _table(rows: list[str]) -> str:
    return "\n".join(["| key | type | default | allowed | meaning |", "|---|---|---|---|---|", *rows])


def _options(group: str) -> dict[str, dict]:
    """The options of ``group`` (wherever a plugin ships them), each composed by Hydra from
    its schema and its file: option name -> its section."""
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra
    from omegaconf import OmegaConf

    from morphdev.cli import CONFIG_MODULE
    from morphdev.registry import use_plugin_configs

    use_plugin_configs()
    out = {}
    GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
            loader = GlobalHydra.instance().config_loader()
            for option in loader.get_group_options(group):
                try:
                    cfg = compose(config_name="config", overrides=[f"{group}={option}"])
                except Exception as err:
                    _problem(f"config reference: {group}={option} does not compose: {str(err).splitlines()[0]}")
                    continue
                out[option] = OmegaConf.to_container(cfg[group], resolve=True)
    finally:
        GlobalHydra.instance().clear()
    return out


def _first_line(*objs: Any) -> str:
    """The first line of the first object's own docstring (not inherited, not a dataclass's
    generated ``Name(field=...)`` signature)."""
    for obj in objs:
        doc = (obj.__doc__ or "").strip() if obj is not None else ""
        if doc and not doc.startswith(f"{getattr(obj, '__name__', '')}("):
            return _md(doc.splitlines()[0])
    return ""


def config_reference() -> str:
    """Markdown: the run's top-level keys, then every group with its options and keys."""
    from morphdev.config import RunConfig
    from morphdev.registry import get_registry

    registry = get_registry()
    for name, why in registry.failed.items():
        _problem(f"config reference: plugin {name} failed to load: {why}")
    out = ["### Top level", "",
           "Keys of `conf/config.yaml` itself, validated by `morphdev.config.RunConfig` "
           "(the episode is shared by every backend).", "", _table(_rows(RunConfig, "")), ""]
    for group, kind in GROUP_KINDS.items():
        options = _options(group)
        out += [f"### `{group}`: {kind}", ""]
        if group == "record":
            out += ["Not a group with options: `record` is a section of `conf/config.yaml` "
                    "(`record=false` turns recording off).", ""]
            options = {"(config.yaml)": {"name": "rerun"}}
        else:
            out += [f"Choose with `{group}=<option>` (files `conf/{group}/<option>.yaml` in the plugin "
                    f"that ships it); each option extends a registered {kind}'s schema and sets the keys "
                    "that differ.", "",
                    "| option | registered name | keys it sets apart from the defaults |", "|---|---|---|"]
        by_name: dict[str, list[str]] = {}
        for option, data in options.items():
            by_name.setdefault(data.get("name", "?"), []).append(option)
            if group == "record":
                continue
            try:
                schema = registry.entry(kind, data.get("name", "?")).config
            except Exception:
                _problem(f"config reference: {group}={option} names unknown {kind} {data.get('name')!r}")
                continue
            defaults = {f.name: _default(f) for f in dataclasses.fields(schema)} if schema else {}
            changed = ", ".join(f"`{k}={_cell(v)[1:-1]}`" for k, v in data.items()
                                if k != "name" and defaults.get(k) != v) or "(defaults)"
            out.append(f"| `{group}={option}` | `{data.get('name')}` | {changed} |")
        out.append("")
        for entry in registry.entries():
            if entry.kind != kind or entry.distribution != "morphdev":
                continue
            opts = ", ".join(f"`{group}={o}`" for o in by_name.get(entry.name, []) if not o.startswith("("))
            out += [f"#### {kind} `{entry.name}`", ""]
            summary = _first_line(entry.factory, entry.config).rstrip(".")
            schema = f"schema `{entry.config.__module__}.{entry.config.__qualname__}`, " if entry.config else ""
            out += [(f"{summary}. " if summary else "")
                    + f"({schema}plugin `{entry.plugin}`{'; options ' + opts if opts else ''})", ""]
            if entry.config is not None:
                out += [_table(_rows(entry.config, group)), ""]
    return "\n".join(out)


# --- hooks and interfaces ---------------------------------------------------------------------

def _md(text: str) -> str:
    """Docstrings are reStructuredText-ish: ``code`` and :role:`~a.b.C` become Markdown code."""
    text = re.sub(r":\w+:`~?([^`]+)`", lambda m: f"`{m.group(1).split('.')[-1]}`", text)
    return re.sub(r"``([^`]+)``", r"`\1`", text)


def _doc(obj: Any) -> str:
    return _md(inspect.cleandoc(obj.__doc__ or "(no docstring)"))


def _sig(func: Any) -> str:
    try:  # annotations are strings (from __future__ import annotations): drop their quotes
        return str(inspect.signature(func)).replace("'", "")
    except (TypeError, ValueError):
        return "(...)"


def hook_reference() -> str:
    """Markdown: every hookspec of morphdev/hookspecs.py and the interfaces plugins implement."""
    import importlib

    from morphdev import hookspecs

    out = ["### Hooks", "", f"Module `morphdev.hookspecs` (project name `{hookspecs.PROJECT}`; "
           "implement with `@morphdev.hookimpl`).", ""]
    for name, fn in inspect.getmembers(hookspecs, inspect.isfunction):
        if not hasattr(fn, f"{hookspecs.PROJECT}_spec"):
            continue
        out += [f"#### `{name}{_sig(fn)}`", "", _doc(fn), ""]
    out += ["### Interfaces", "", "The abstract classes a factory returns an instance of "
            "(the factory is usually the class itself).", ""]
    for target in INTERFACES:
        module, cls_name = target.split(":")
        cls = getattr(importlib.import_module(module), cls_name)
        out += [f"#### `{module}.{cls_name}`", "", _doc(cls), ""]
        for meth_name, meth in cls.__dict__.items():
            if meth_name.startswith("_") and meth_name != "__init__":
                continue
            func = meth.__func__ if isinstance(meth, (classmethod, staticmethod)) else meth
            if isinstance(func, property):
                func = func.fget
            if not callable(func) or not func.__doc__:
                continue
            out += [f"- `{meth_name}{_sig(func)}`: " + " ".join(_doc(func).split()), ""]
    return "\n".join(out)


GENERATORS = {"config": config_reference, "hooks": hook_reference}


# --- the MkDocs hook --------------------------------------------------------------------------

def on_page_markdown(markdown: str, page, config, files) -> str:  # noqa: ARG001 (MkDocs' signature)
    for marker, which in MARKERS.items():
        if marker in markdown:
            markdown = markdown.replace(marker, GENERATORS[which]())
    return markdown


if __name__ == "__main__":
    print(GENERATORS[sys.argv[1] if len(sys.argv) > 1 else "config"]())
    raise SystemExit(1 if _problems else 0)
