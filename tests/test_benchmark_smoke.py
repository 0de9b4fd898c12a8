"""The benchmark runs end to end in its smoke mode and writes its table (never a timing test)."""
from __future__ import annotations

import subprocess
import sys

import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.slow  # runs the benchmark in a subprocess

pytest.importorskip("mujoco")


def test_benchmark_smoke_writes_the_results_table(tmp_path):
    out = tmp_path / "results.md"
    proc = subprocess.run(
        [sys.executable, "-m", "benchmarks", "--smoke", "--out", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f"wrote {out}" in proc.stdout
    text = out.read_text()
    for needle in ("# Benchmark results", "### mujoco / quadruped", "raw: python mj_step", "raw: 2 processes",
                   "| serial |", "batched x2", "pool x2", "b/a", "1 vs 2 workers/threads",
                   "outside simulation", "Default run", "Peak RSS"):
        assert needle in text, needle
    assert "| bitwise |" in text  # every evaluator agreed with serial on the same controllers
