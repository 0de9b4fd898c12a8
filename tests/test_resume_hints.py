"""Finding the unfinished run to continue: a stopped run's line gives the absolute
``resume=<dir>`` form, and a command that does not continue an unfinished run of its config
(other ``generations=``, another working directory) says in one line that it exists and how
to continue it."""
from __future__ import annotations

import signal

import pytest

from morphdev import runindex
from tests.conftest import run_cli
from tests.reliability.test_resume import start, wait_for_generation

ARGS = ["generations=30", "learner.population=6", "seed=4", "record=false"]


def stopped(cwd, args=ARGS):
    """A run of ``args`` in ``cwd``'s default directory, stopped by Ctrl-C after generation 1:
    its directory and the stop's line."""
    proc = start(args, cwd)
    wait_for_generation(proc, 1)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    (run,) = [p.parent for p in (cwd / "outputs").glob("*/*/.hydra")]
    return run, err.strip().splitlines()[-1]


@pytest.mark.slow
def test_a_stopped_run_names_the_resume_form_and_a_command_elsewhere_finds_it(tmp_path):
    here, there = tmp_path / "here", tmp_path / "there"
    here.mkdir()
    there.mkdir()
    run, line = stopped(here)
    assert line.startswith(f"morphdev: interrupted; generations up to ") and f" are saved in {run}; " in line
    assert line.endswith(f"; run the same command again to resume (from any directory: python -m morphdev "
                         f"resume={run.resolve()})"), line
    assert [e["dir"] for e in runindex.unfinished_all()] == [run.resolve()]

    # the same command in another directory: a new run, and a line about the one in `here`
    elsewhere = run_cli(*ARGS, "generations=2", cwd=there)
    assert elsewhere.returncode == 0, elsewhere.stderr
    first = elsewhere.stdout.splitlines()[0]
    assert first == (f"morphdev: note: an unfinished run of this config is in {run.resolve()} (started from another "
                     "directory; generations 0-1 of 30 saved); this command starts a new run; to continue that one "
                     f"instead: python -m morphdev resume={run.resolve()} generations=2")

    # the same config with other generations= in the same directory: the line, with its generations
    longer = run_cli(*ARGS, "generations=3", cwd=here)
    assert longer.returncode == 0, longer.stderr
    assert longer.stdout.splitlines()[0] == (
        f"morphdev: note: an unfinished run of this config is in {run.resolve()} (with generations=30; generations "
        f"0-1 of 30 saved); this command starts a new run; to continue that one instead: python -m morphdev "
        f"resume={run.resolve()} generations=3")

    # doing what the line says continues it; finished, it is no longer noted
    done = run_cli(f"resume={run.resolve()}", "generations=3", cwd=there)
    assert done.returncode == 0 and "resuming" in done.stdout, done.stderr
    assert (run / "summary.json").exists()
    assert runindex.unfinished_all() == []
    again = run_cli(*ARGS, "generations=2", cwd=there)
    assert again.returncode == 0 and "note: an unfinished run" not in again.stdout


def test_the_index_notes_a_run_and_forgets_it_when_it_finishes_or_is_gone(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    runindex.note_unfinished(run, "abc", 30)
    assert runindex.unfinished("abc") == []  # no generation saved yet: nothing to continue
    (run / "checkpoint.json").write_text("{}")
    assert runindex.unfinished("abc") == [{"dir": run.resolve(), "generations": 30}]
    assert runindex.unfinished("other") == []
    runindex.note_finished(run)
    assert runindex.unfinished("abc") == []
    runindex.note_unfinished(run, "abc", 30)
    (run / "checkpoint.json").unlink()
    run.rmdir()
    assert runindex.unfinished("abc") == [] and runindex.unfinished_all() == []  # gone: dropped


def test_a_state_folder_that_cannot_be_written_never_stops_a_run(tmp_path, monkeypatch):
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    monkeypatch.setenv(runindex.STATE_ENV, str(blocked))
    runindex.note_unfinished(tmp_path, "abc", 3)
    runindex.note_finished(tmp_path)
    assert runindex.unfinished("abc") == []
