"""Progress through the command line: lines in a pipe, a bar on a terminal, the log file, the done line."""
import fcntl
import os
import pty
import re
import struct
import sys
import termios

import pytest

from morphdev.progress import Progress, duration
from tests.conftest import run_cli

TINY = ["generations=4", "learner.population=6", "growth.until=3", "record=false"]
LINE = re.compile(r"^gen ([0-9]+)/4  stage .* m  best .*  elapsed [0-9]+:[0-9]{2}  left ([0-9]+:[0-9]{2}|\?)$")
DONE = re.compile(r"^done: 4 generations, 24 evaluations in [0-9.]+ s; final leg 0\.1750 m at stage 1\.000; "
                  r"best of the last generation [-+][0-9.]+ \(best ever [-+][0-9.]+\); results in (.+)$")


@pytest.mark.slow
def test_a_pipe_gets_one_line_per_generation_the_log_file_gets_them_too(tmp_path):
    run = tmp_path / "run"
    out = run_cli(*TINY, f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    counts = [int(m.group(1)) for m in map(LINE.match, lines) if m]
    assert counts == [1, 2, 3, 4], out.stdout  # the last line of a 4-generation run: gen 4/4
    done = DONE.match(lines[-1])
    assert done and done.group(1) == str(run), lines[-1]
    log = (run / "__main__.log").read_text().splitlines()
    logged = [line.split(" - ", 1)[1] for line in log if "[morphdev.run]" in line]
    assert logged[-5:] == lines[-5:]  # the four generations and the done line


@pytest.mark.slow
def test_progress_false_keeps_the_console_quiet_but_not_the_log(tmp_path):
    run = tmp_path / "run"
    out = run_cli(*TINY, "progress=false", f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 0 and out.stdout == "", out.stdout
    assert (run / "__main__.log").read_text().count("gen ") == 4


def in_a_terminal(args, cwd, columns=150):
    """Run ``python -m morphdev args`` on a pseudo-terminal; return (exit code, what it showed)."""
    pid, fd = pty.fork()
    if pid == 0:  # the child: the terminal is its stdin, stdout and stderr
        os.chdir(cwd)
        os.environ.pop("HYDRA_FULL_ERROR", None)
        os.execv(sys.executable, [sys.executable, "-m", "morphdev", *args])
    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
    shown = b""
    while True:
        try:
            chunk = os.read(fd, 65536)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        shown += chunk
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), shown.decode(errors="replace")


@pytest.mark.slow
def test_a_terminal_gets_a_bar_with_elapsed_and_time_left(tmp_path):
    code, shown = in_a_terminal([*TINY, f"hydra.run.dir={tmp_path / 'run'}"], tmp_path)
    assert code == 0, shown[-2000:]
    frames = [f.strip() for f in re.split(r"[\r\n]+", shown) if f.strip()]
    bars = [f for f in frames if f.startswith("gen ") and "|" in f]
    assert bars and all(" elapsed, " in f and " left" in f for f in bars), frames
    assert bars[-1].startswith("gen 4/4 |") and "best " in bars[-1]
    assert not any(LINE.match(f) for f in frames)  # no plain lines beside the bar
    assert DONE.match(frames[-1]), frames[-1]


@pytest.mark.slow
def test_a_sweep_ends_with_the_command_that_analyzes_it(tmp_path):
    sweep = tmp_path / "sweep"
    out = run_cli("-m", "generations=2", "learner.population=4", "record=false", "seed=0,1",
                  f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.splitlines()[-1] == (f"morphdev: sweep done: 2 of 2 runs finished in {sweep}; "
                                           f"analyze it: python -m morphdev.analyze {sweep}")
    assert "job 1: gen 2/2 " in out.stdout  # a sweep's lines say whose they are


@pytest.mark.parametrize("seconds,text", [(0, "0:00"), (59.4, "0:59"), (61, "1:01"), (3600, "1:00:00"),
                                          (86399, "23:59:59")])
def test_durations(seconds, text):
    assert duration(seconds) == text


def test_time_left_is_this_sessions_mean_generation_times_the_generations_to_go(monkeypatch):
    clock = iter([100.0, 100.0, 130.0])  # created, started, asked: 30 s for 3 generations
    monkeypatch.setattr("morphdev.progress.time.perf_counter", lambda: next(clock))
    progress = Progress(10, first=2, enabled=False)
    progress.start()
    assert progress.left(5) == pytest.approx(30 / 3 * 5)
