"""Write the reference pages of the docs from the code, so that they cannot drift.

    python docs/gen_reference.py                # (re)write every page below in docs/reference/
    python docs/gen_reference.py --check        # exit 1 naming each committed page that is stale
    python docs/gen_reference.py --out DIR      # write the pages into DIR instead
    python docs/gen_reference.py body           # print one page (config, hooks or body)

The pages are committed Markdown, read in the repository as they are and rendered by MkDocs
like any other page:

    reference/configuration.md   every config group, option and key (the schema dataclasses,
                                 their ``bounded`` ranges and help texts, and the options
                                 the plugins ship, as Hydra composes them)
    reference/hooks.md           every hookspec of ``morphdev/hookspecs.py`` and the plugin
                                 interfaces, from their signatures and docstrings
    reference/body.md            the data model: Body, Link, Joint and GrowthQuantity, their
                                 fields (from the ``Attributes:`` sections of their docstrings)
                                 and methods

tests/test_docs_reference.py regenerates them into a temporary directory and compares. A key
without a help text, a field without a description or a built-in plugin that fails to load
is printed on stderr and makes the command exit 1.
"""
from __future__ import annotations

import argparse
import dataclasses
import inspect
import re
import sys
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
INTERFACES = ("morphdev.morphology:Morphology", "morphdev.growth:GrowthSchedule",
              "morphdev.development:Development",
              "morphdev.simulator:Simulator", "morphdev.learner:Learner", "morphdev.learner:Candidates",
              "morphdev.evaluator:Evaluator", "morphdev.descriptor:Descriptor", "morphdev.analyze:Analyzer",
              "morphdev.recorder:Recorder", "morphdev.tracker:Tracker",
              "morphdev.plugins:Registry")
RUN = "morphdev.run:Run"

# The data model's classes, in the order reference/body.md documents them.
DATA_MODEL = ("morphdev.body:Body", "morphdev.body:Link", "morphdev.body:Joint", "morphdev.morphology:GrowthQuantity",
              "morphdev.development:Lifetimes", "morphdev.simulator:GrowthPlan")
_problems: list[str] = []


def _problem(msg: str) -> None:
    _problems.append(msg)
    print(f"gen_reference: {msg}", file=sys.stderr)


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
    """The field's annotation as written, ``|`` escaped for a Markdown table."""
    text = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
    return text.replace("|", "\\|")


def _cell(value: Any) -> str:
    text = yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()
    return f"`{text}`".replace("|", "\\|")


def _rows(schema: type, prefix: str, help_table: dict | None = None) -> list[str]:
    rows = []
    for f in dataclasses.fields(schema):
        key = f"{prefix}.{f.name}" if prefix else f.name
        default = _default(f)
        if dataclasses.is_dataclass(default):
            # EpisodeConfig's fields carry comments, not ``bounded`` help: --help's table has their text
            from morphdev.config import EPISODE_HELP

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

    from morphdev.precheck import CONFIG_MODULE
    from morphdev.plugins import use_plugin_configs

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
                # an option adding no section (tracker=none) sets nothing
                out[option] = OmegaConf.to_container(cfg[group], resolve=True) if group in cfg else {}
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
    from morphdev.plugins import GROUP_KINDS, get_registry

    registry = get_registry()
    for name, why in registry.failed.items():
        _problem(f"config reference: plugin {name} failed to load: {why}")
    out = ["## Top level", "",
           "Keys of `conf/config.yaml` itself, validated by `morphdev.config.RunConfig` "
           "(the episode is shared by every backend).", "", _table(_rows(RunConfig, "")), ""]
    for group, kind in GROUP_KINDS.items():
        options = _options(group)
        out += [f"## `{group}`: {kind}", ""]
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
            if not data:
                out.append(f"| `{group}={option}` | (none) | adds nothing to the config: no {kind} |")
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
            out += [f"### {kind} `{entry.name}`", ""]
            summary = _first_line(entry.factory, entry.config).rstrip(".")
            schema = f"schema `{entry.config.__module__}.{entry.config.__qualname__}`, " if entry.config else ""
            out += [(f"{summary}. " if summary else "")
                    + f"({schema}plugin `{entry.plugin}`{'; options ' + opts if opts else ''})", ""]
            if entry.config is not None:
                out += [_table(_rows(entry.config, group)), ""]
    out += _nested_groups(registry)
    return "\n".join(out)


def _nested_groups(registry) -> list[str]:
    """The kinds configured inside another part's section (``learner/descriptor``): their
    options and keys, as the groups' above."""
    from morphdev.plugins import NESTED_GROUPS

    out = []
    for kind, group in NESTED_GROUPS.items():
        prefix = group.replace("/", ".")
        out += [f"## `{group}`: {kind}", "",
                f"Chosen with `{group}=<option>` inside the section of the part that uses it (files "
                f"`conf/{group}/<option>.yaml` in the plugin that ships it); its keys are `{prefix}.*`.", ""]
        for entry in registry.entries():
            if entry.kind != kind or entry.distribution != "morphdev":
                continue
            summary = _first_line(entry.factory, entry.config).rstrip(".")
            schema = f"schema `{entry.config.__module__}.{entry.config.__qualname__}`, " if entry.config else ""
            out += [f"### {kind} `{entry.name}`", "",
                    (f"{summary}. " if summary else "") + f"({schema}plugin `{entry.plugin}`; option `{group}={entry.name}`)",
                    ""]
            if entry.config is not None:
                out += [_table(_rows(entry.config, prefix)), ""]
    return out


# --- hooks and interfaces ---------------------------------------------------------------------

def _md(text: str) -> str:
    """Docstrings are reStructuredText-ish: ``code`` and :role:`~a.b.C` become Markdown code."""
    # Sphinx's rule: `~a.b.C` shows C, `a.b.C` all of it
    text = re.sub(r":\w+:`(~?)([^`]+)`", lambda m: f"`{m.group(2).split('.')[-1] if m.group(1) else m.group(2)}`", text)
    text = re.sub(r"``([^`]+)``", r"`\1`", text)
    # Outside code, "[0, 1] [A]" would be a reference link ([text][label]) to Markdown: escape
    # the second bracket of such a pair.
    parts = text.split("`")
    parts[::2] = [re.sub(r"\](\s?)\[", r"]\1\\[", part) for part in parts[::2]]
    return "`".join(parts)


def _doc(obj: Any) -> str:
    return _md(inspect.cleandoc(obj.__doc__ or "(no docstring)"))


def _sig(func: Any) -> str:
    try:  # annotations are strings (from __future__ import annotations): drop their quotes
        return str(inspect.signature(func)).replace("'", "")
    except (TypeError, ValueError):
        return "(...)"


def hook_reference() -> str:
    """Markdown: every hookspec of morphdev/hookspecs.py, the run object and the interfaces plugins implement."""
    from morphdev import hookspecs

    out = ["## Hooks", "", f"Module `morphdev.hookspecs` (project name `{hookspecs.PROJECT}`; "
           "implement with `from morphdev import hookimpl` and `@hookimpl`), in the order a run calls "
           "them; an implementation takes only the arguments it needs.", ""]
    for name, fn in vars(hookspecs).items():  # the module's own order: the order of a run
        if inspect.isfunction(fn) and hasattr(fn, f"{hookspecs.PROJECT}_spec"):
            out += [f"### `{name}{_sig(fn)}`", "", _doc(fn), ""]
    out += ["## The run", "", "The object every run hook gets as `run`.", ""]
    out += _class_section(RUN)
    out += ["## Interfaces", "", "The abstract classes a factory returns an instance of "
            "(the factory is usually the class itself).", ""]
    for target in INTERFACES:
        out += _class_section(target)
    return "\n".join(out)


def _class_section(target: str) -> list[str]:
    """A class's docstring and its public methods' (and ``__init__``'s) first lines."""
    import importlib

    module, cls_name = target.split(":")
    cls = getattr(importlib.import_module(module), cls_name)
    out = [f"### `{module}.{cls_name}`", "", _doc(cls), ""]
    for meth_name, meth in cls.__dict__.items():
        if meth_name.startswith("_") and meth_name != "__init__":
            continue
        if isinstance(meth, property):
            if meth.fget.__doc__:
                out += [f"- `{meth_name}` (property): " + " ".join(_doc(meth.fget).split()), ""]
            continue
        func = meth.__func__ if isinstance(meth, (classmethod, staticmethod)) else meth
        if not callable(func) or not func.__doc__:
            continue
        out += [f"- `{meth_name}{_sig(func)}`: " + " ".join(_doc(func).split()), ""]
    return out


# --- the data model ---------------------------------------------------------------------------

def _attributes(doc: str) -> tuple[str, dict[str, str]]:
    """Split a Google-style docstring into its text before ``Attributes:`` and that section's
    descriptions (name -> one line of Markdown)."""
    text = inspect.cleandoc(doc or "")
    before, found, section = text.partition("\nAttributes:\n")
    described: dict[str, str] = {}
    name = None
    for line in section.splitlines() if found else []:
        if not line.strip():
            break  # the section ends at its first blank line
        m = re.match(r"    (\w+): (.*)", line)
        if m:
            name = m.group(1)
            described[name] = m.group(2)
        elif name and line.startswith("        "):
            described[name] += " " + line.strip()
        else:
            break
    return before.strip(), {k: _md(v) for k, v in described.items()}


def _value(f: dataclasses.Field) -> str:
    if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:  # type: ignore[misc]
        return "(required)"
    return f"`{_default(f)!r}`".replace("|", "\\|")


def body_reference() -> str:
    """Markdown: the fields, properties and methods of every class of :data:`DATA_MODEL`."""
    import importlib

    from morphdev import body

    out = ["Module `morphdev.body` (and `morphdev.morphology` for `GrowthQuantity`): frozen "
           "dataclasses, constructed with keywords or in field order. `Vec3` is "
           f"`{body.Vec3}`: x, y, z in metres unless a field says otherwise.", ""]
    # the module's docstring without its summary line: the frames and roles every backend assumes
    out += ["## Conventions", "", _md(inspect.cleandoc(body.__doc__ or "")).partition("\n\n")[2], ""]
    for target in DATA_MODEL:
        module, cls_name = target.split(":")
        cls = getattr(importlib.import_module(module), cls_name)
        intro, described = _attributes(cls.__doc__)
        out += [f"## `{cls_name}`", "", f"`{module}.{cls_name}`: {_md(intro)}", "",
                "| field | type | default | meaning |", "|---|---|---|---|"]
        for f in dataclasses.fields(cls):
            if f.name not in described:
                _problem(f"body reference: {module}.{cls_name}.{f.name} is not described in its Attributes section")
            out.append(f"| `{f.name}` | `{_type(f)}` | {_value(f)} | {described.get(f.name, '')} |")
        out.append("")
        members = []
        for name, member in cls.__dict__.items():
            if name.startswith("_"):
                continue
            if isinstance(member, property):
                members.append(f"- `{name}` (property): " + " ".join(_doc(member.fget).split()))
            elif inspect.isfunction(member):
                members.append(f"- `{name}{_sig(member)}`: " + " ".join(_doc(member).split()))
        if members:
            out += members + [""]
    return "\n".join(out)


# --- the pages ---------------------------------------------------------------------------------

NOTICE = ("<!-- Generated by docs/gen_reference.py from the code: do not edit. After changing a schema, an "
          "option, a hookspec, an interface or the body's classes, run `python docs/gen_reference.py`; "
          "tests/test_docs_reference.py fails while this page is stale. -->")
PAGES = {
    "config": ("reference/configuration.md", "Configuration reference", (
        "Every config group, option and key of morphdev's built-in plugins, from their schema dataclasses "
        "and the option files they ship. Ranges: ≥, >, ≤, < are the `bounded` bounds; a list value is checked "
        "element-wise; \"allowed\" is empty where a schema's `check()` does the checking. A plugin package "
        "documents its own keys (and `python -m morphdev --cfg job morph=<its option>` shows them); "
        "[Configuration](../configuration.md) explains how the tree is composed."), config_reference),
    "hooks": ("reference/hooks.md", "Hook and interface reference", (
        "Every hook a plugin may implement (`morphdev/hookspecs.py`) and the interfaces its factories return, "
        "from their signatures and docstrings. [Writing plugins](../plugins.md) shows them at work."),
        hook_reference),
    "body": ("reference/body.md", "The body: Body, Link, Joint", (
        "The engine-neutral data a morphology returns for each growth stage and every backend compiles. "
        "[Writing plugins](../plugins.md#a-morphology-from-scratch) builds one from scratch."), body_reference),
}


def render(which: str) -> str:
    """The whole Markdown page ``which`` (a key of :data:`PAGES`)."""
    _, title, intro, generate = PAGES[which]
    return "\n".join([NOTICE, "", f"# {title}", "", intro, "", generate().rstrip(), ""])


def write(out_dir: Path = DOCS) -> list[Path]:
    """Write every page under ``out_dir`` (``reference/<page>.md``); return their paths."""
    written = []
    for which, (rel, *_) in PAGES.items():
        path = out_dir / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(render(which), encoding="utf-8")
        written.append(path)
    return written


def stale(out_dir: Path = DOCS) -> list[str]:
    """The pages under ``out_dir`` that differ from what the code generates now."""
    out = []
    for which, (rel, *_) in PAGES.items():
        path = out_dir / rel
        if not path.is_file() or path.read_text(encoding="utf-8") != render(which):
            out.append(rel)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Write docs/reference/*.md from the code.")
    parser.add_argument("page", nargs="?", choices=sorted(PAGES), help="print this page instead of writing")
    parser.add_argument("--out", type=Path, default=DOCS, help="the docs directory to write into (default: docs/)")
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if a page is stale")
    args = parser.parse_args(argv)
    if args.page:
        print(render(args.page), end="")
    elif args.check:
        for rel in stale(args.out):
            _problem(f"docs/{rel} is stale: run python docs/gen_reference.py")
    else:
        for path in write(args.out):
            print(f"wrote {path.relative_to(args.out)}")
    return 1 if _problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
