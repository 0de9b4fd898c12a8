"""The repository stands alone: no file points at a path outside it or at a document it does not hold."""
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Absolute paths of a development machine, and the study's source documents, which live
# outside the repository (docs/paper.md states what they say).
# The top folders of home and work directories on the machines we know; a path under one
# of them is somebody's machine.
MACHINE_ROOTS = ("work", "home", "root", "Users")
OUTSIDE = re.compile(r"(?<![\w.])/(?:" + "|".join(MACHINE_ROOTS) + r")/|PAPER-PROTOCOL\.md|AUTHORS-SCENES\.md|\bspec/")


def tracked_text_files():
    names = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    for name in names.splitlines():
        path = ROOT / name
        if path.is_file() and path.suffix not in {".png", ".npz", ".rrd"}:
            try:
                yield name, path.read_text()
            except UnicodeDecodeError:
                continue


@pytest.mark.slow
def test_no_file_refers_to_a_path_outside_the_repository():
    hits = [f"{name}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)}"
            for name, text in tracked_text_files() if name != "tests/test_self_contained.py"
            for m in OUTSIDE.finditer(text)]
    assert not hits, "\n".join(hits)


def test_the_pattern_finds_what_it_is_for():
    assert OUTSIDE.search("see spec/PAPER-PROTOCOL.md")
    assert all(OUTSIDE.search(f"cd /{root}/project") for root in MACHINE_ROOTS)
    assert not OUTSIDE.search("docs/paper.md, /tmp/morphdev-slurm, plugins/legged/conf/morph")
