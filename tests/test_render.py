"""python -m morphdev.render: a recorded gait drawn without a display (GIF, PNG filmstrip; MP4
only with ffmpeg), from a tiny real run's recording.rrd."""
from __future__ import annotations

import csv
import dataclasses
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
def test_mp4_without_a_system_ffmpeg_uses_the_wheels(run_dir, tmp_path):
    """No ffmpeg on PATH: the one the imageio-ffmpeg wheel ships writes the MP4."""
    empty = tmp_path / "bin"
    empty.mkdir()  # a PATH with no ffmpeg on it, whatever this machine has installed
    mp4 = tmp_path / "g.mp4"
    done = subprocess.run([sys.executable, "-m", "morphdev.render", str(run_dir), "--out", str(mp4)],
                          capture_output=True, text=True, timeout=300, env={"PATH": str(empty)})
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("31 frames at 10 fps")
    head = mp4.read_bytes()[:12]
    assert head[4:8] == b"ftyp" and mp4.stat().st_size > 10_000  # an ISO media file


@pytest.mark.slow
def test_mp4_without_any_ffmpeg_says_what_to_do(run_dir, tmp_path):
    empty = tmp_path / "bin"
    empty.mkdir()
    hidden = tmp_path / "hide"
    hidden.mkdir()  # an imageio_ffmpeg that is not there, shadowing the installed one
    (hidden / "imageio_ffmpeg.py").write_text("raise ImportError('imageio_ffmpeg is not installed here')\n")
    done = subprocess.run([sys.executable, "-m", "morphdev.render", str(run_dir), "--out", str(tmp_path / "g.mp4")],
                          capture_output=True, text=True, timeout=300,
                          env={"PATH": str(empty), "PYTHONPATH": str(hidden)})
    assert done.returncode == 2
    assert "an .mp4 needs ffmpeg: pip install 'morphdev[video]'" in done.stderr and "--out gait.gif" in done.stderr
    assert done.stderr.strip().count("\n") == 0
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
def test_replay_draws_the_replayed_episode(run_dir, tmp_path):
    gif = tmp_path / "replay.gif"
    done = run_cli(str(run_dir), "--video", str(gif), cwd=tmp_path, module="morphdev.replay")
    assert done.returncode == 0, done.stderr
    assert f"{gif}: the replayed episode, 3.00 s, 31 frames at 10 fps" in done.stdout
    with Image.open(gif) as im:
        assert im.n_frames == 31


@pytest.mark.slow
def test_replay_video_of_a_run_made_with_record_false(tmp_path):
    run = tmp_path / "run"
    out = run_cli("generations=2", "learner.population=4", "record=false", f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert not list(run.glob("*.rrd"))
    png = tmp_path / "replay.png"
    done = run_cli(str(run), "--video", str(png), cwd=tmp_path, module="morphdev.replay")
    assert done.returncode == 0, done.stderr
    assert "recording:" not in done.stdout  # the run records nothing, nor does its replay
    assert f"{png}: the replayed episode, 3.00 s, 6 of 31 frames" in done.stdout
    with Image.open(png) as im:
        pixels = np.asarray(im.convert("RGB")).astype(int)
    assert (np.abs(pixels - BODY_BLUE).max(-1) <= 12).sum() > 200
    bad = run_cli(str(run), "--video", str(tmp_path / "replay.avi"), cwd=tmp_path, module="morphdev.replay")
    assert bad.returncode == 2 and "unknown format .avi" in bad.stderr


def _episode(stage: float, legs: int = 4):
    """A stage's body standing on MuJoCo for 3 s, as the renderer draws it."""
    from morphdev.plugins import get_registry
    from morphdev_plugins.rerun.render import episode_from_trajectory

    registry = get_registry()
    body = registry.build("morphology", "legged", {"legs": legs}, prefix="morph").body(stage)
    sim = registry.build("simulator", "mujoco", {}, prefix="sim")
    try:
        trajectory = sim.trajectory(body, np.zeros((30, body.n_controls)))
    finally:
        sim.close()
    return body, episode_from_trajectory(body, trajectory)


@pytest.mark.slow
def test_the_camera_frames_the_robot_on_every_axis_at_one_scale(run_dir):
    from morphdev_plugins.rerun.reader import read_episodes
    from morphdev_plugins.rerun.render import MARGIN, corners, extent, window

    episode = read_episodes(run_dir / "recording.rrd")[2]
    size = extent(episode)
    for frame in range(episode.frames):
        limits = window(episode, frame, size)
        pts = corners(episode, frame).reshape(-1, 3)
        assert np.all(pts[:, :2] >= limits[:2, 0] - 1e-9) and np.all(pts[:, :2] <= limits[:2, 1] + 1e-9)
        span = np.ptp(limits, axis=1)
        # the robot's own extent plus the margin, not the whole episode's travel
        assert span[:2] == pytest.approx(size[:2] + 2 * MARGIN)
        assert limits[2, 0] == 0.0 and limits[2, 1] >= pts[:, 2].max()


@pytest.mark.slow
def test_the_robot_fills_the_picture_and_its_growth_joints_slides_are_drawn(tmp_path):
    from morphdev_plugins.rerun.render import render

    colours = [BODY_BLUE, (230, 120, 60), (230, 180, 60), (200, 60, 60)]
    for stage in (0.0, 1.0):
        body, episode = _episode(stage)
        assert episode.slides.shape == (31, 4, 2, 3)
        length = np.linalg.norm(episode.slides[0, :, 1] - episode.slides[0, :, 0], axis=-1)
        assert length == pytest.approx([body.setpoint(j) for j in body.growth_joints], abs=1e-9)
        png = tmp_path / f"stage{stage:g}.png"
        render(episode, png, frames=1)
        with Image.open(png) as im:
            pixels = np.asarray(im.convert("RGB")).astype(int)
        robot = np.zeros(pixels.shape[:2], dtype=bool)
        for c in colours:
            robot |= np.abs(pixels - np.asarray(c)).max(-1) <= 40
        ys, xs = np.nonzero(robot)
        # the robot spans most of the picture (it spanned a third of it when the camera
        # covered the whole episode's travel)
        assert (xs.max() - xs.min()) / pixels.shape[1] > 0.4 and (ys.max() - ys.min()) / pixels.shape[0] > 0.35
        # the same picture without the slides: they are what differs, and only where they have a length
        bare = tmp_path / f"stage{stage:g}-bare.png"
        render(dataclasses.replace(episode, slides=None), bare, frames=1)
        with Image.open(bare) as im:
            changed = (np.abs(np.asarray(im.convert("RGB")).astype(int) - pixels).max(-1) > 30).sum()
        assert (changed > 300) == (stage == 1.0), changed  # at stage 0 the slides have no length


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
