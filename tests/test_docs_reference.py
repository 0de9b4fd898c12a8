"""The committed reference pages (docs/reference/*.md) are what docs/gen_reference.py writes
from the code now, and docs/concepts.md's table of groups, kinds and interfaces names real
classes."""
from __future__ import annotations

import difflib
import importlib
import importlib.util
import re
import subprocess
import sys

import pytest

from tests.conftest import ROOT

DOCS = ROOT / "docs"
PAGES = ("reference/configuration.md", "reference/hooks.md", "reference/body.md")


@pytest.mark.slow
def test_the_committed_reference_pages_are_current(tmp_path):
    r = subprocess.run([sys.executable, str(DOCS / "gen_reference.py"), "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    # exit 1 and a line on stderr: a key without help, a field without a description, a plugin
    # that failed to load
    assert r.returncode == 0, r.stderr
    stale = {}
    for rel in PAGES:
        fresh, committed = (tmp_path / rel).read_text(), (DOCS / rel).read_text()
        if fresh != committed:
            stale[rel] = "".join(difflib.unified_diff(committed.splitlines(True), fresh.splitlines(True),
                                                      f"committed {rel}", f"generated {rel}", n=1))
    assert not stale, ("stale; run python docs/gen_reference.py:\n" + "\n".join(stale.values()))[:6000]


def test_the_committed_hook_and_body_pages_are_current():
    """The fast subset's check (no Hydra, no subprocess): the pages written from docstrings."""
    spec = importlib.util.spec_from_file_location("gen_reference", DOCS / "gen_reference.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    for which in ("hooks", "body"):
        rel = gen.PAGES[which][0]
        assert (DOCS / rel).read_text() == gen.render(which), f"docs/{rel} is stale: run python docs/gen_reference.py"


def test_the_reference_pages_are_in_the_nav_and_no_page_holds_a_placeholder():
    nav = (ROOT / "mkdocs.yml").read_text()
    for rel in (*PAGES, "reference/api.md"):
        assert f": {rel}" in nav, rel
    placeholders = [p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md") if "<!-- morphdev:" in p.read_text()]
    assert not placeholders, placeholders


def test_the_generated_pages_hold_the_data_model_the_hooks_and_the_legged_keys():
    config, hooks, body = ((DOCS / rel).read_text() for rel in PAGES)
    from morphdev import hookspecs
    from morphdev.body import Body, Joint, Link

    for cls in (Body, Link, Joint):
        for name in cls.__dataclass_fields__:
            assert f"| `{name}` |" in body, (cls.__name__, name)
    assert "`setpoint(self, joint: Joint | str) -> float`" in body
    for name in ("morphdev_register", "morphdev_config_dirs", "morphdev_run_start", "morphdev_generation_save",
                 "morphdev_generation_end", "morphdev_run_end"):
        assert hasattr(hookspecs, name) and f"### `{name}(" in hooks, name
    assert "| `morph.pair_x` | list |" in config
    assert "`pair_x=[0.145, -0.145, -0.445]`" in config  # what morph=hexapod sets


def concepts_table() -> list[list[str]]:
    """The rows of docs/concepts.md's table "config group | plugin kind | interface"."""
    text = (DOCS / "concepts.md").read_text()
    head = text.index("| config group | plugin kind | interface")
    rows = []
    for line in text[head:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in line.strip("|").split("|")])
    return rows


def test_the_concepts_table_names_every_kind_its_group_and_real_interfaces():
    from morphdev.plugins import GROUP_KINDS, KINDS

    rows = concepts_table()
    kinds = {row[1].strip("`"): row[0] for row in rows}
    assert set(KINDS) <= set(kinds)
    for group, kind in GROUP_KINDS.items():
        assert kinds[kind] == f"`{group}`", kind
    named = 0
    for row in rows:
        for cls_name, module in re.findall(r"`(\w+)` \(`([\w.]+)`\)", row[2]):
            assert hasattr(importlib.import_module(module), cls_name), f"{module}.{cls_name}"
            named += 1
    assert named >= len(KINDS)

