"""python -m morphdev.render: a recorded gait drawn without a display (GIF, PNG filmstrip; MP4
only with ffmpeg), from a tiny real run's recording.rrd."""
from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from morphdev.render import main as render_main
from tests.conftest import run_cli

BODY_BLUE = np.array([90, 140, 220])  # the recorder's colour of the body plate


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("render")
    run = tmp / "run"
    out = run_cli("generations=3", "learner.population=6", "growth.until=2", "record.every=2",
                  f"hydra.run.dir={run}", cwd=tmp)
    assert out.returncode == 0, out.stderr
    return run


@pytest.mark.slow
def test_gif_through_the_cli_has_a_frame_per_control_step(run_dir):
    done = subprocess.run([sys.executable, "-m", "morphdev.render", str(run_dir)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    gif = run_dir / "gait-g0002.gif"  # the last recorded generation (0 and 2 are recorded)
    assert done.stdout.strip() == f"{gif}: generation 2 (recorded: 0, 2), 3.00 s episode, 31 frames at 10 fps"
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 31  # the start pose and 30 control steps
        assert im.info["duration"] == 100  # real time: 0.1 s per control step
        first = np.asarray(im.convert("RGB"))
        im.seek(30)
        last = np.asarray(im.convert("RGB"))
    assert first.shape == last.shape and np.abs(first.astype(int) - last).sum(-1).astype(bool).mean() > 0.005


@pytest.mark.slow
def test_png_filmstrip_of_a_chosen_generation_shows_the_robot(run_dir, tmp_path, capsys):
    png = tmp_path / "strip.png"
    done = render_main([str(run_dir / "recording.rrd"), "--out", str(png), "--generation", "0", "--frames", "4"])
    assert (done["generation"], done["frames"], done["of"]) == (0, 4, 31)
    assert "generation 0 (recorded: 0, 2)" in capsys.readouterr().out
    with Image.open(png) as im:
        assert im.format == "PNG"
        pixels = np.asarray(im.convert("RGB")).astype(int)
    # the body plate is drawn in its recorded colour (flat shading: the colour itself)
    assert (np.abs(pixels - BODY_BLUE).max(-1) <= 12).sum() > 200
    wide = tmp_path / "wide.png"
    render_main([str(run_dir), "--out", str(wide), "--generation", "0", "--frames", "8"])
    with Image.open(wide) as im:
        assert im.width > 1.6 * pixels.shape[1]  # 8 panels against 4


@pytest.mark.slow
@pytest.mark.parametrize("args, message", [
    (["--generation", "1"], "generation 1 is not recorded; recorded: 0, 2"),
    (["--out", "gait.avi"], "unknown format .avi; give a .png, .gif or .mp4 file"),
    (["--frames", "0"], "--frames 0: must be >= 1"),
])
def test_bad_requests_are_one_line(run_dir, args, message, capsys):
    with pytest.raises(SystemExit) as stop:
        render_main([str(run_dir), *args])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert message in err and err.strip().count("\n") == 0


@pytest.mark.slow
def test_mp4_without_ffmpeg_says_what_to_do(run_dir, tmp_path):
    empty = tmp_path / "bin"
    empty.mkdir()  # a PATH with no ffmpeg on it, whatever this machine has installed
    done = subprocess.run([sys.executable, "-m", "morphdev.render", str(run_dir), "--out", str(tmp_path / "g.mp4")],
                          capture_output=True, text=True, timeout=300, env={"PATH": str(empty)})
    assert done.returncode == 2
    assert "an .mp4 needs ffmpeg on PATH" in done.stderr and "--out gait.gif" in done.stderr
    assert not (tmp_path / "g.mp4").exists()


@pytest.mark.slow
def test_a_run_without_recording_says_so(tmp_path, capsys):
    (tmp_path / "run").mkdir()
    with pytest.raises(SystemExit):
        render_main([str(tmp_path / "run")])
    assert "no recording.rrd (the run was made with record=false" in capsys.readouterr().err


@pytest.mark.slow
def test_import_loads_neither_matplotlib_nor_rerun():
    code = "import sys, morphdev.render; assert not {'matplotlib', 'rerun'} & set(sys.modules)"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


@pytest.mark.slow
def test_replay_draws_its_own_recording(run_dir, tmp_path):
    gif = tmp_path / "replay.gif"
    done = run_cli(str(run_dir), "--video", str(gif), cwd=tmp_path, module="morphdev.replay")
    assert done.returncode == 0, done.stderr
    assert f"{gif}: generation 0 (recorded: 0), 3.00 s episode, 31 frames" in done.stdout
    with Image.open(gif) as im:
        assert im.n_frames == 31


@pytest.mark.slow
def test_the_read_back_examples_of_the_docs_run(run_dir, monkeypatch):
    """docs/watching.md's Python blocks, in order, on a real recording.rrd."""
    import re

    from tests.conftest import ROOT

    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "watching.md").read_text(), flags=re.S)
    assert len(blocks) == 3
    monkeypatch.chdir(run_dir)
    scope: dict = {}
    for block in blocks:
        exec(block, scope)
    with open(run_dir / "history.csv", newline="") as fh:
        history = [float(row["best"]) for row in csv.DictReader(fh)]
    assert [scope["best"][g] for g in sorted(scope["best"])] == pytest.approx(history)
    assert scope["ep"].generation == 2 and scope["ep"].centers.shape == (31, 13, 3)
