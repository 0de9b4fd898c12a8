"""The documentation: a strict MkDocs build (broken docs fail `make test`), the references
generated from the code, and the plugin of docs/plugins.md built from the page alone."""
from __future__ import annotations

import csv
import dataclasses
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT, run_cli


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, f"mkdocs build --strict failed:\n{r.stdout}\n{r.stderr}"
    yield out
    shutil.rmtree(out, ignore_errors=True)


def text_of(html: Path) -> str:
    return re.sub(r"<[^>]+>", "", html.read_text())


@pytest.mark.slow
def test_every_page_of_the_nav_is_built(site):
    for page in ("getting-started", "concepts", "configuration", "plugins", "morphology", "backends",
                 "learners", "study"):
        assert (site / page / "index.html").is_file(), page


@pytest.mark.slow
def test_configuration_reference_lists_every_builtin_key(site):
    from morphdev.registry import get_registry

    text = text_of(site / "configuration" / "index.html")
    assert "<!-- morphdev:" not in text
    group = {"simulator": "sim", "morphology": "morph", "growth": "growth", "learner": "learner",
             "evaluator": "evaluator", "recorder": "record"}
    checked = 0
    for entry in get_registry().entries():
        if entry.distribution != "morphdev" or entry.kind not in group or entry.config is None:
            continue
        assert f"{entry.kind} {entry.name}" in text
        for f in dataclasses.fields(entry.config):
            assert f"{group[entry.kind]}.{f.name}" in text, (entry.name, f.name)
            checked += 1
    assert checked > 50
    for key in ("generations", "episode.control_steps", "episode.physics_dt", "morph.range_start_fraction"):
        assert key in text


@pytest.mark.slow
def test_hook_reference_lists_every_hookspec(site):
    from morphdev import hookspecs

    text = text_of(site / "plugins" / "index.html")
    specs = [n for n in dir(hookspecs) if hasattr(getattr(hookspecs, n), "morphdev_spec")]
    assert specs and all(f"{n}(" in text for n in specs)
    assert "morphdev.simulator.Simulator" in text and "simulate_batch(" in text


@pytest.mark.slow
def test_generator_reports_nothing_missing():
    r = subprocess.run([sys.executable, str(ROOT / "docs" / "gen_reference.py"), "config"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "has no help text" not in r.stderr, r.stderr


def plugin_files_from_docs() -> dict[str, str]:
    """The fenced blocks of docs/plugins.md whose first line is ``# file: <path>``."""
    page = (ROOT / "docs" / "plugins.md").read_text()
    files = {}
    for block in re.findall(r"```\w*\n(.*?)```", page, flags=re.S):
        first, _, rest = block.partition("\n")
        if first.startswith("# file: "):
            files[first.removeprefix("# file: ").strip()] = block
    return files


@pytest.mark.slow
def test_the_plugin_written_from_the_docs_works(tmp_path):
    files = plugin_files_from_docs()
    assert set(files) == {"pyproject.toml", "morphdev_sqrt/__init__.py", "morphdev_sqrt/conf/growth/sqrt.yaml"}
    src, target = tmp_path / "morphdev-sqrt", tmp_path / "site-packages"
    for rel, content in files.items():
        (src / rel).parent.mkdir(parents=True, exist_ok=True)
        (src / rel).write_text(content)
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
                    "--no-compile", "--target", str(target), str(src)],
                   check=True, capture_output=True, text=True, timeout=120)
    env = {"PYTHONPATH": os.pathsep.join(p for p in (str(target), os.environ.get("PYTHONPATH")) if p)}
    r = run_cli("--help", cwd=tmp_path, env=env)
    assert any(line.startswith("growth: ") and "sqrt" in line.split(": ")[1].split(", ") for line in r.stdout.splitlines())
    run_dir = tmp_path / "run"
    r = run_cli("growth=sqrt", "growth.until=4", "generations=2", "learner.population=4", "record=false",
                f"hydra.run.dir={run_dir}", cwd=tmp_path, env=env, timeout=240)
    assert r.returncode == 0, r.stderr[-3000:]
    with open(run_dir / "history.csv") as fh:
        assert [float(row["stage"]) for row in csv.DictReader(fh)] == [0.0, 0.5]  # sqrt(1/4)
    r = run_cli("growth=sqrt", "growth.until=0", cwd=tmp_path, env=env)
    assert r.returncode == 2 and r.stderr.strip() == "morphdev: error: growth.until=0: must be >= 1"
