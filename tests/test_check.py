"""python -m morphdev.check: a morphology's body described from its data, stood for a second on
zero targets on every engine, and drawn; on every built-in morphology (the docs' example
body plugin: tests/test_docs_examples.py)."""
from __future__ import annotations

import re

import numpy as np
import pytest
from PIL import Image

from morphdev.check import main as check_main

ENGINES = ("mujoco", "pybullet", "dart", "ode")


def _ode_here() -> bool:
    from morphdev_plugins.ode import binding

    try:
        binding.load()
    except Exception:
        return False
    return True


@pytest.mark.slow
@pytest.mark.parametrize("morph,legs", [("quadruped", 4), ("hexapod", 6), ("octopod", 8)])
def test_every_built_in_morphology_is_described_stands_on_every_engine_and_is_drawn(morph, legs, tmp_path,
                                                                                      monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert check_main([f"morph={morph}"]) == 0
    out = capsys.readouterr().out
    for stage, leg in ((0, "0.1000"), (1, "0.1750")):
        head = re.search(rf"^morph={morph} \(plugin legged\) at stage {stage}: body legged{legs}, (\d+) links, "
                         rf"(\d+) joints \((\d+) controlled, (\d+) growth\), total mass ([0-9.]+) kg, leg {leg} m$",
                         out, flags=re.M)
        assert head, out[:3000]
        links, joints, controlled, growth = (int(g) for g in head.groups()[:4])
        assert (links, joints, controlled, growth) == (1 + 3 * legs, 3 * legs, 2 * legs, legs)
        picture = tmp_path / f"check-{morph}-stage{stage}.png"
        with Image.open(picture) as im:
            assert im.format == "PNG" and im.width > 600
    assert "lowest point 0.5 mm above the ground" in out
    assert out.count("controls (") == 2 and f"leg{legs // 2 - 1}r_lift" in out
    ran = [e for e in ENGINES if e != "ode" or _ode_here()]
    for engine in ran:
        assert len(re.findall(rf"^    {engine}: stands: root height ", out, flags=re.M)) == 2, out[-2000:]
    assert "does NOT stand" not in out


@pytest.mark.slow
def test_a_body_that_tips_over_is_said_not_to_stand(tmp_path, monkeypatch, capsys):
    """Two legs at the front of the body: it tips onto its back end."""
    monkeypatch.chdir(tmp_path)
    assert check_main(["morph.legs=2", "morph.pair_x=[0.145]", "stage=1", "--sims", "mujoco,pybullet", "--no-image"]) == 1
    captured = capsys.readouterr()
    assert re.search(r"^    mujoco: does NOT stand: .* tilt (\d+\.\d) deg$", captured.out, flags=re.M), captured.out
    assert captured.err.strip() == "morphdev: check: legged2 does not stand on mujoco at stage 1, pybullet at stage 1"
    assert not list(tmp_path.glob("*.png"))


def test_the_standing_verdict_follows_its_tolerances():
    from morphdev.check import DRIFT_TOL, HEIGHT_TOL, Standing

    still = Standing("x", 0.089, 0.0884, 0.0005, 0.0, 0.0)
    assert still.stands and abs(still.sank) < 1e-3
    assert not Standing("x", 0.089, 0.089 - 0.0005 - HEIGHT_TOL - 1e-4, 0.0005, 0.0, 0.0).stands  # sank
    assert not Standing("x", 0.089, 0.0884, 0.0005, DRIFT_TOL * 1.1, 0.0).stands  # slid
    assert not Standing("x", 0.089, 0.0884, 0.0005, 0.0, 12.0).stands  # tipped
    assert not Standing("x", 0.089, float("nan"), 0.0005, float("nan"), float("nan")).stands
    assert "blew up" in Standing("x", 0.089, float("nan"), 0.0005, float("nan"), float("nan")).line()


@pytest.mark.parametrize("args,line", [
    (["morph=tripd"], "morphdev: error: morph=tripd: unknown option; known: hexapod, octopod, quadruped"),
    (["--sims", "bullet"], "morphdev: error: --sims bullet: unknown bullet; known: dart, mujoco, ode, pybullet"),
    (["stage=2"], "morphdev: error: stage=2: stage must be in [0, 1]"),
    (["--image", "x.gif", "stage=0"], "morphdev: error: --image x.gif: give a .png file"),
    (["--image", "x.png"], "morphdev: error: --image x.png: one picture per stage; give stage=<x> with it"),
])
def test_bad_input_is_one_line(args, line, capsys):
    with pytest.raises(SystemExit) as stop:
        check_main(args)
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(line) and "\n" not in err, err


@pytest.mark.slow
def test_the_picture_frames_the_start_pose(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert check_main(["stage=0", "--sims", "mujoco", "--image", "start.png"]) == 0
    assert "picture: start.png (the start pose, and after 1 s on mujoco)" in capsys.readouterr().out
    pixels = np.asarray(Image.open(tmp_path / "start.png").convert("RGB")).astype(int)
    body_blue = (np.abs(pixels - np.array([90, 140, 220])).max(-1) <= 40)
    assert body_blue.sum() > 2000  # the body plate, in both panels
