"""``python -m morphdev.replay --targets FILE.csv``: a gait written elsewhere, on any robot."""
import csv
import subprocess
import sys

import numpy as np
import pytest

from morphdev.episode import EpisodeConfig, fitness_from
from morphdev.plugins import get_registry
from morphdev.testing.gaits import trot

pytestmark = pytest.mark.slow  # each test here starts the CLI or a real run


def write(path, names, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        w.writerows(rows)


def cli(*args):
    return subprocess.run([sys.executable, "-m", "morphdev.replay", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_a_trot_file_scores_what_the_simulator_scores_in_any_column_order(tmp_path):
    reg = get_registry()
    body = reg.build("morphology", "legged", {"legs": 6, "pair_x": [0.145, -0.145, -0.445],
                                              "body_center_x": -0.15, "body_mass": 4.0,
                                              "body_size": [0.6, 0.15, 0.01]}, prefix="morph").body(1.0)
    targets = trot(body, 30)
    names = [j.name for j in body.controlled]
    sim = reg.build("simulator", "mujoco", {}, prefix="sim", episode=EpisodeConfig())
    raw = sim.simulate_batch(body, targets[None])
    expect = fitness_from(raw.front_start, raw.front_end, raw.unstable, EpisodeConfig(), body.front_x0)[0][0]
    order = names[::-1]  # columns by name, in any order
    write(tmp_path / "gait.csv", order, [[row[names.index(n)] for n in order] for row in targets])
    out = cli("--targets", tmp_path / "gait.csv", "morph=hexapod", "sim=mujoco")
    assert out.returncode == 0, out.stderr
    assert f"fitness (head_x) {expect:+.6f}" in out.stdout
    assert "legged6 at stage 1.000" in out.stdout


@pytest.mark.parametrize("case,message", [
    ("wrong_robot", "unknown ['leg2l_swing'"),
    ("short", "10 rows, the episode has 30 control steps"),
    ("text", "row 5, column leg0r_swing: 'fast' is not a number (radians)"),
    ("ragged", "row 5 has 7 numbers; every row needs 8, one per column of the header (radians)"),
    ("nan", "finite numbers"),
    ("empty", "empty; it needs a header row"),
])
def test_bad_target_files_are_refused_in_one_line(tmp_path, case, message):
    body = get_registry().build("morphology", "legged", {"legs": 4}).body(1.0)
    names = [j.name for j in body.controlled]
    rows = np.zeros((30, 8)).tolist()
    if case == "wrong_robot":
        names = names + ["leg2l_swing"]
        rows = np.zeros((30, 9)).tolist()
    elif case == "short":
        rows = rows[:10]
    elif case == "nan":
        rows[3][2] = "nan"
    elif case == "text":
        rows[3][2] = "fast"
    elif case == "ragged":
        rows[3] = rows[3][:7]
    write(tmp_path / "gait.csv", names, rows)
    if case == "empty":
        (tmp_path / "gait.csv").write_text("")
    out = cli("--targets", tmp_path / "gait.csv")
    assert out.returncode == 2
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1
