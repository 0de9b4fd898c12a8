"""The repository stands alone: no file points at a path outside it or at a document it does not hold."""
import posixpath
import re
import subprocess
from pathlib import Path, PurePosixPath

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


# A file the docs or the code cite as the repository's: a path under one of its top folders
# (``docs/concepts.md``, ``plugins/rerun/reader.py``), or a bare document name (``DESIGN.md``).
# A path resolves from the repository's root or from any folder above the citing file (a
# plugin names its own ``conf/morph/hexapod.yaml``). The tests are not scanned: they name the
# temporary files they write.
TOP_FOLDERS = ("docs", "morphdev", "plugins", "benchmarks", "conf", "tests")
CITED = re.compile(r"(?<![\w./-])((?:(?:" + "|".join(TOP_FOLDERS) + r")/[\w./-]*[\w-]\.(?:md|py|sh|toml|yaml|yml))"
                   r"|[\w-]+\.md)(?![\w/-])")
# Markdown links to a file of the repository, relative to the page: ``[text](results/x/report.md)``.
LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)]*)?\)")
# Files cited that belong to someone else's package, not to this repository.
NOT_OURS = {
    ("docs/backends.md", "tests/test_conformance.py"),  # a backend package's own test module
    ("docs/plugins.md", "conf/morph/stretch.yaml"),  # the page's example package, written by its code
    ("docs/plugins.md", "conf/growth/sqrt.yaml"),
}


def missing_files(name: str, text: str, tracked: set[str]) -> list[str]:
    """The files that ``text`` (the content of tracked file ``name``) cites and the repository
    does not hold."""
    folders = {str(PurePosixPath(t).parent) for t in tracked}
    bases = [str(p) for p in PurePosixPath(name).parents]  # the citing file's folders, then the root "."
    basenames = {PurePosixPath(t).name for t in tracked}
    out = []
    for m in CITED.finditer(text):
        ref = m.group(1)
        if (name, ref) in NOT_OURS:
            continue
        if "/" in ref:
            found = any(posixpath.normpath(posixpath.join(b, ref)) in tracked | folders for b in bases)
        else:
            found = ref in basenames
        if not found:
            out.append(ref)
    if name.endswith(".md"):
        for m in LINK.finditer(text):
            target = m.group(1)
            if re.match(r"[a-z][a-z0-9+.-]*:", target):  # https:, mailto:
                continue
            if posixpath.normpath(posixpath.join(posixpath.dirname(name), target)) not in tracked | folders:
                out.append(target)
    return list(dict.fromkeys(out))


@pytest.mark.slow
def test_every_file_the_docs_and_the_code_cite_is_in_the_repository():
    files = dict(tracked_text_files())
    tracked = set(subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                                 check=True).stdout.split())
    hits = [f"{name}: {ref}" for name, text in files.items() if not name.startswith("tests/")
            for ref in missing_files(name, text, tracked)]
    assert not hits, "cited but not in the repository:\n" + "\n".join(hits)


def test_the_citation_check_finds_a_missing_file_and_only_that():
    tracked = {"docs/concepts.md", "plugins/legged/conf/morph/hexapod.yaml", "plugins/legged/config.py",
               "tests/conformance/test_conformance.py", "README.md"}
    assert missing_files("docs/learners.md", "the facts live in DESIGN.md (known pitfalls)", tracked) == ["DESIGN.md"]
    assert missing_files("docs/x.md", "see `tests/test_conformance.py`", tracked) == ["tests/test_conformance.py"]
    assert missing_files("docs/x.md", "[it](missing.md) and [that](concepts.md#resuming)", tracked) == ["missing.md"]
    fine = ("docs/concepts.md, README.md, tests/conformance/test_conformance.py, a run's .hydra/config.yaml, "
            "history.csv, https://example.org/page.md, [c](concepts.md)")
    assert missing_files("docs/x.md", fine, tracked) == []
    assert missing_files("plugins/legged/config.py", "conf/morph/hexapod.yaml beside the plugin", tracked) == []
