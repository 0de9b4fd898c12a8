"""Corrupt or truncated run files: one line naming the file and what to do, exit 2, nothing
overwritten; doing what the line says then gives the files of an uninterrupted run."""
import json
import shutil

import pytest

from tests.conftest import run_cli
from tests.reliability.test_resume import history

pytestmark = pytest.mark.slow  # each test here starts the CLI or a real run

ARGS = ["learner.population=4", "seed=3", "record=false"]


def files(run):
    # the lock file is the lock's own bookkeeping: the refused process wrote its pid there
    return {p.relative_to(run): p.read_bytes() for p in sorted(run.rglob("*")) if p.is_file()
            and p.name != ".morphdev.lock"}


def cut_short(path):
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def garbage_line(path):
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join([*lines[:2], "\x00\x00 not, a row\r\n", *lines[2:]]))


def other_format(path):
    path.write_text(json.dumps({**json.loads(path.read_text()), "format": 99}))


def rows_lost(path):
    data = json.loads(path.read_text())
    path.write_text(json.dumps({**data, "rows": data["rows"][:1]}))


# (file, how it is spoilt, what the line says, whether moving the file away repairs the run)
CASES = [
    ("checkpoint.json", cut_short, "move it away to start the run afresh", True),
    ("checkpoint.json", rows_lost, "move it away to start the run afresh", True),
    ("checkpoint.json", other_format, "of format 99, morphdev", False),
    ("history.csv", garbage_line, "line 3 is not a row of a run", True),
    ("best.json", cut_short, "is not JSON", True),
    ("summary.json", lambda p: p.write_text("[1, 2"), "is not JSON", True),
]


@pytest.mark.parametrize("name,spoil,says,movable", CASES, ids=[f"{c[0]}-{c[1].__name__}" for c in CASES])
def test_corrupt_file_is_refused_in_one_line_and_nothing_is_overwritten(tmp_path, name, spoil, says, movable):
    straight = tmp_path / "straight"
    assert run_cli(*ARGS, "generations=5", f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    run = tmp_path / "run"
    assert run_cli(*ARGS, "generations=3", f"hydra.run.dir={run}", cwd=tmp_path).returncode == 0
    spoil(run / name)
    before = files(run)
    out = run_cli(*ARGS, "generations=5", f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    assert lines[0].startswith("morphdev: error: ") and str(run / name) in lines[0] and says in lines[0], lines[0]
    assert files(run) == before
    if movable:  # what the line says to do works
        shutil.move(run / name, tmp_path / name)
        again = run_cli(*ARGS, "generations=5", f"hydra.run.dir={run}", cwd=tmp_path)
        assert again.returncode == 0, again.stderr
        assert history(run) == history(straight)
        assert (run / "best.json").read_text() == (straight / "best.json").read_text()


def test_runs_csv_without_its_columns_and_a_best_json_that_is_not_json_are_one_line(tmp_path):
    bad = tmp_path / "runs.csv"
    bad.write_text("morph,seed,generation,best\nquadruped,0,0,0.1\n")
    out = run_cli(str(bad), "--out", str(tmp_path / "analysis"), cwd=tmp_path, module="morphdev.analyze")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and str(bad) in out.stderr and "needs columns" in out.stderr
    assert bad.read_text() == "morph,seed,generation,best\nquadruped,0,0,0.1\n"
    run = tmp_path / "run"
    assert run_cli(*ARGS, "generations=1", f"hydra.run.dir={run}", cwd=tmp_path).returncode == 0
    (run / "best.json").write_text("{oops")
    out = run_cli(str(run), cwd=tmp_path, module="morphdev.replay")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "best.json" in out.stderr
    assert (run / "best.json").read_text() == "{oops"
