"""Shared helpers for the test suite."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True, scope="session")
def plugin_configs():
    """Tests compose with Hydra in-process: the plugins' schemas and option files must be
    visible to it, as the command line makes them (morphdev.plugins.use_plugin_configs)."""
    from morphdev.plugins import use_plugin_configs

    use_plugin_configs()


@pytest.fixture(autouse=True)
def run_index(tmp_path_factory, monkeypatch):
    """Every run notes itself in the user's index of unfinished runs (morphdev.runindex): each
    test's runs, in-process and in the processes it starts, in an index of the test's own."""
    from morphdev.runindex import STATE_ENV

    folder = tmp_path_factory.mktemp("state")
    monkeypatch.setenv(STATE_ENV, str(folder))
    return folder


def shipped_option(group: str, option: str) -> dict:
    """The shipped option ``group=option`` as a run gets it: its plugin's schema and its option
    file, composed by Hydra; the section, ``name`` included."""
    from omegaconf import OmegaConf

    from morphdev.replay import compose_config

    return OmegaConf.to_container(compose_config([f"{group}={option}"])[group], resolve=True)


def run_history(overrides: list[str], run_dir: Path) -> list[dict]:
    """Run the experiment ``overrides`` compose to in-process (``run_experiment``, no
    recording, no progress bar) into ``run_dir``; its history.csv rows without the wall time."""
    import csv

    from morphdev.experiment import plan, run_experiment
    from morphdev.replay import compose_config

    cfg = compose_config([*overrides, "record=false", "progress=false", "hydra.mode=RUN"])
    run_experiment(plan(cfg), run_dir)
    with (run_dir / "history.csv").open(newline="") as f:
        return [{k: v for k, v in row.items() if k != "wall_s"} for row in csv.DictReader(f)]


def run_cli(*args: str, cwd: Path, env: dict | None = None, timeout: float = 300, module: str = "morphdev"):
    """Run ``python -m morphdev`` in a subprocess; return the CompletedProcess."""
    full_env = {**os.environ, **(env or {})}
    full_env.pop("HYDRA_FULL_ERROR", None)
    return subprocess.run(
        [sys.executable, "-m", module, *args], cwd=cwd, env=full_env, capture_output=True, text=True, timeout=timeout
    )


@pytest.fixture
def cli(tmp_path):
    """Call the CLI with the run directory inside tmp_path."""

    def call(*args: str, **kw):
        return run_cli(*args, cwd=tmp_path, **kw)

    return call


def check_species_columns(rows: list[dict], modifier: float, floor: float, low: int, high: int) -> None:
    """Each generation's threshold is the last one moved by ``modifier`` towards [low, high]
    species; species only disappear as counted in species_removed."""
    for r in rows:
        assert isinstance(r["species"], int) and r["species"] >= 1 and r["compat_threshold"] > 0
        assert 0 <= r["species_removed"] <= r["species"]
    for prev, cur in zip(rows, rows[1:]):
        step = modifier if prev["species"] > high else -modifier if prev["species"] < low else 0.0
        assert cur["compat_threshold"] == pytest.approx(max(prev["compat_threshold"] + step, floor), abs=1e-12)
        assert cur["species"] >= prev["species"] - prev["species_removed"]


def install_plugin(tmp_path_factory, folder: str):
    """pip-install the plugin in ``plugins/<folder>`` the way a user installs one, into a
    temporary target directory; yields that directory (for PYTHONPATH: :func:`with_plugin`), so
    the test venv stays as it was. Built from a copy: setuptools writes build/ and *.egg-info
    next to the sources."""
    import shutil
    import subprocess
    import sys

    tmp = tmp_path_factory.mktemp(folder)
    src, target = tmp / "src", tmp / "site"
    shutil.copytree(ROOT / "plugins" / folder, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation", "--no-compile",
                    "--target", str(target), str(src)], check=True, capture_output=True, text=True, timeout=120)
    yield str(target)
    shutil.rmtree(tmp, ignore_errors=True)


def with_plugin(path: str) -> dict:
    """The environment that puts an installed plugin's directory first on PYTHONPATH."""
    import os

    return {"PYTHONPATH": os.pathsep.join(p for p in (path, os.environ.get("PYTHONPATH")) if p)}
