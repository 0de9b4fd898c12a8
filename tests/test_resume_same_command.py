"""The same command continues its newest unfinished run (or sweep) in the default directories.

Through the command line with real signals: after kill -9 or SIGTERM the same command line,
run again in the same working directory, finishes the run in its directory with the files of
an uninterrupted run; a finished run is never touched; ``resume=new`` and another config
start a fresh directory.
"""
import json
import signal

import pytest

from tests.conftest import run_cli
from tests.reliability.test_resume import history, start, wait_for_generation

# 30 generations: a run stopped after generation 2 is still running when the signal lands.
ARGS = ["generations=30", "learner.population=6", "seed=4", "record=false"]


def run_dirs(cwd):
    return sorted(p.parent for p in (cwd / "outputs").glob("*/*/.hydra"))


def files(run):
    return {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()}


def stopped_run(cwd, sig, at=2):
    """Start the run of ARGS in ``cwd``'s default directory; stop it with ``sig`` after generation ``at``."""
    proc = start(ARGS, cwd)
    wait_for_generation(proc, at)
    proc.send_signal(sig)
    proc.communicate(timeout=60)
    (run,) = run_dirs(cwd)
    assert not (run / "summary.json").exists()
    return proc, run


def straight(tmp_path):
    path = tmp_path / "straight"
    assert run_cli(*ARGS, f"hydra.run.dir={path}", cwd=tmp_path).returncode == 0
    return path


@pytest.mark.slow
def test_after_kill_9_the_same_command_continues_the_run_in_its_directory(tmp_path):
    reference = straight(tmp_path)
    work = tmp_path / "work"
    work.mkdir()
    _, run = stopped_run(work, signal.SIGKILL)
    out = run_cli(*ARGS, cwd=work)
    assert out.returncode == 0, out.stderr
    first = out.stdout.splitlines()[0]
    assert first.startswith(f"morphdev: continuing the unfinished run of this command in {run.relative_to(work)} ")
    assert first.endswith("; resume=new starts a fresh one")
    assert run_dirs(work) == [run]  # no new directory
    assert history(run) == history(reference)
    assert (run / "best.json").read_text() == (reference / "best.json").read_text()


@pytest.mark.slow
def test_after_sigterm_the_same_command_continues_and_a_finished_run_is_never_touched(tmp_path):
    reference = straight(tmp_path)
    proc, run = stopped_run(tmp_path, signal.SIGTERM)
    assert proc.returncode == 143
    assert run_cli(*ARGS, cwd=tmp_path).returncode == 0
    assert history(run) == history(reference)
    finished = files(run)
    again = run_cli(*ARGS, cwd=tmp_path)  # the run is finished: a new one starts beside it
    assert again.returncode == 0 and "continuing" not in again.stdout, again.stderr
    assert files(run) == finished
    assert len(run_dirs(tmp_path)) == 2


@pytest.mark.slow
def test_resume_new_and_another_config_start_fresh_directories(tmp_path):
    _, run = stopped_run(tmp_path, signal.SIGKILL)
    kept = files(run)
    fresh = run_cli(*ARGS, "resume=new", cwd=tmp_path)
    assert fresh.returncode == 0 and "continuing" not in fresh.stdout, fresh.stderr
    other = run_cli(*[a for a in ARGS if not a.startswith("seed=")], "seed=5", cwd=tmp_path)
    assert other.returncode == 0 and "continuing" not in other.stdout, other.stderr
    longer = run_cli(*ARGS, "generations=31", cwd=tmp_path)  # another command: another run
    assert longer.returncode == 0 and "continuing" not in longer.stdout, longer.stderr
    assert files(run) == kept and len(run_dirs(tmp_path)) == 4
    assert "continuing" in run_cli(*ARGS, cwd=tmp_path).stdout  # the unfinished one is still there


@pytest.mark.slow
def test_resume_new_refuses_a_fixed_directory_that_holds_a_run(tmp_path):
    run = tmp_path / "run"
    assert run_cli(*ARGS, f"hydra.run.dir={run}", cwd=tmp_path).returncode == 0
    out = run_cli(*ARGS, f"hydra.run.dir={run}", "resume=new", cwd=tmp_path)
    assert out.returncode == 2
    assert out.stderr.strip() == (f"morphdev: error: resume=new: {run} holds a run already; choose another "
                                  "hydra.run.dir, or leave out resume=new to continue it")


@pytest.mark.slow
def test_the_same_command_while_its_run_is_running_is_refused(tmp_path):
    args = ["generations=400", "learner.population=6", "seed=2", "record=false"]
    first = start(args, tmp_path)
    try:
        wait_for_generation(first, 1)
        again = run_cli(*args, cwd=tmp_path, timeout=120)
        assert again.returncode == 75, again.stderr
        line = again.stderr.strip().splitlines()[-1]
        assert f"pid {first.pid} on " in line and "resume=new" in line
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait(timeout=30)


SWEEP = ["-m", "generations=6", "learner.population=6", "record=false", "seed=0,1,2"]


@pytest.mark.slow
def test_a_killed_sweep_is_continued_by_the_same_command_and_ends_with_the_analyze_command(tmp_path):
    reference = tmp_path / "ref"
    assert run_cli("-m", *SWEEP[1:], f"hydra.sweep.dir={reference}", cwd=tmp_path).returncode == 0
    work = tmp_path / "work"
    work.mkdir()
    proc = start(SWEEP, work)
    for line in proc.stdout:  # job 1 has finished a generation: job 0 is done, 2 not started
        if line.startswith("job 1: gen 2/"):
            break
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    (sweep,) = [p.parent for p in (work / "multirun").glob("*/*/multirun.yaml")]
    rel = sweep.relative_to(work)
    out = run_cli(*SWEEP, cwd=work)
    assert out.returncode == 0, out.stderr[-2000:]
    lines = out.stdout.splitlines()
    assert lines[0] == (f"morphdev: continuing the unfinished sweep of this command in {rel} (1 of 3 runs "
                        "finished); resume=new starts a fresh one")
    assert lines[-1] == (f"morphdev: sweep done: 3 of 3 runs finished in {rel}; "
                         f"analyze it: python -m morphdev.analyze {rel}")
    for job in ("0", "1", "2"):
        assert history(sweep / job) == history(reference / job), job
        summary = json.loads((sweep / job / "summary.json").read_text())
        assert summary["generations"] == 6
    # Finished: the same command now starts a new sweep directory.
    again = run_cli(*SWEEP, cwd=work)
    assert again.returncode == 0 and "continuing" not in again.stdout
    assert len(list((work / "multirun").glob("*/*/multirun.yaml"))) == 2


@pytest.mark.slow
def test_a_command_started_in_the_same_second_as_another_gets_its_own_directory(tmp_path):
    """The default directory is named by the second: a taken one is never written into."""
    from datetime import datetime, timedelta

    now = datetime.now()
    taken = [tmp_path / "outputs" / t.strftime("%Y-%m-%d") / t.strftime("%H-%M-%S")
             for t in (now + timedelta(seconds=s) for s in range(-1, 30))]
    for path in taken:
        path.mkdir(parents=True, exist_ok=True)
        (path / "other.txt").write_text("another command's\n")
    out = run_cli(*ARGS, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    (run,) = run_dirs(tmp_path)
    assert run.name.endswith("_1") and run.with_name(run.name[:-2]) in taken
    assert (run / "summary.json").exists()
    assert all(sorted(p.name for p in path.iterdir()) == ["other.txt"] for path in taken)


def test_unused_dir_counts_up_past_taken_names(tmp_path):
    from morphdev.resume import unused_dir

    base = tmp_path / "a" / "12-00-00"
    assert unused_dir(str(base)) == str(base) and base.is_dir()
    assert unused_dir(str(base)) == f"{base}_1"
    assert unused_dir(str(base)) == f"{base}_2"
