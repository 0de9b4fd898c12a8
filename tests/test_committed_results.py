"""The committed study report regenerates from its committed CSV (docs/results/)."""
import shlex
from pathlib import Path

import pytest

from morphdev.analyze import main as analyze_main

pytestmark = pytest.mark.slow  # each test here analyzes a whole committed study

RESULTS = Path(__file__).resolve().parents[1] / "docs" / "results"
STUDIES = sorted(p.parent for p in RESULTS.glob("*/runs.csv"))


def analyzer_args(study: Path) -> list[str]:
    """How the study was analyzed: the paper's analyzer, or the conditions analyzer (its
    report's title says so) with the study's robustness table."""
    report = (study / "report.md").read_text()
    if not report.startswith("# Development conditions"):
        return []
    # the report's own line to regenerate it: its --analyzer and --set options
    line = next(x for x in report.splitlines() if x.startswith("`python -m morphdev.analyze <this folder>/runs.csv"))
    extra = shlex.split(line.strip("`.").split("runs.csv", 1)[1].split("--out")[0])
    if (study / "robustness.csv").exists():
        extra += ["--set", f"robustness={study / 'robustness.csv'}"]
    return extra


@pytest.mark.parametrize("study", STUDIES, ids=[s.name for s in STUDIES])
def test_report_regenerates_from_runs_csv(study, tmp_path):
    extra = analyzer_args(study)
    written = analyze_main([str(study / "runs.csv"), *extra, "--out", str(tmp_path)])
    assert tmp_path / "report.md" in written
    names = ("report.md", "stats.csv") if extra else ("report.md", "stats.csv", "claims.csv", "end_of_development.csv")
    for name in names:
        assert (tmp_path / name).read_text() == (study / name).read_text(), name
    for figure in study.glob("*.png"):
        assert (tmp_path / figure.name).stat().st_size > 0
