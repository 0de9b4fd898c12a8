"""Draw a recorded episode's boxes with matplotlib (Agg: no display, no GL): a PNG filmstrip,
a GIF (Pillow, which matplotlib depends on) or an MP4 (only where ffmpeg is installed).

Every frame is one control step of the episode as ``recording.rrd`` holds it (``reader.py``):
the same boxes, poses and colours the rerun viewer shows, seen from a fixed camera whose
limits cover the whole episode, so that the robot's progress along +x is visible.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; a cluster node has no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

from .reader import Episode  # noqa: E402

FORMATS = (".png", ".gif", ".mp4")
# the 8 corners of a unit box (signs of the half sizes) and its 6 faces as corner indices
_SIGNS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
_FACES = np.array([[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]])
_PATH_COLOUR = (20 / 255, 160 / 255, 60 / 255)  # the recorder's front path colour


class RenderError(ValueError):
    """A request the recording cannot satisfy (an unrecorded generation, no ffmpeg for .mp4)."""


def corners(episode: Episode, frame: int) -> np.ndarray:
    """World corners [links, 8, 3] of every box at ``frame``."""
    rot = Rotation.from_quat(episode.quaternions[frame]).as_matrix()  # rerun's (x, y, z, w), scipy's order
    local = _SIGNS[None] * episode.half_sizes[frame][:, None, :]
    return episode.centers[frame][:, None, :] + np.einsum("lij,lkj->lki", rot, local)


def _limits(episode: Episode) -> np.ndarray:
    """[3, 2] axis limits holding every box of every frame, with a margin, the ground included."""
    pts = np.concatenate([corners(episode, t) for t in range(episode.frames)]).reshape(-1, 3)
    lo, hi = pts.min(0) - 0.05, pts.max(0) + 0.05
    lo[2] = 0.0
    return np.stack([lo, hi], axis=1)


def draw(ax, episode: Episode, frame: int, limits: np.ndarray, title: str = "") -> None:
    """Draw ``frame`` into the 3D axes ``ax``: ground, the body's path so far, the boxes."""
    ax.cla()
    # mplot3d orders whole collections by their mean depth, which puts the large ground over
    # the boxes standing on it; drawn in the order given, the ground stays below
    ax.computed_zorder = False
    (x0, x1), (y0, y1), _ = limits
    ground = [[(x0, y0, 0), (x1, y0, 0), (x1, y1, 0), (x0, y1, 0)]]
    ax.add_collection3d(Poly3DCollection(ground, facecolors=(0.88, 0.88, 0.88, 1.0), edgecolors="none", zorder=0))
    path = episode.centers[: frame + 1, 0].copy()
    path[:, 2] = 0.0  # the body's track on the ground
    if len(path) > 1:
        ax.add_collection3d(Line3DCollection([path], colors=[_PATH_COLOUR], linewidths=1.5, zorder=1))
    faces = corners(episode, frame)[:, _FACES].reshape(-1, 4, 3)
    colours = np.repeat(episode.colors[frame] / 255.0, len(_FACES), axis=0)
    ax.add_collection3d(Poly3DCollection(faces, facecolors=colours, edgecolors=(0.2, 0.2, 0.2, 0.6),
                                         linewidths=0.3, zorder=2))
    ax.set(xlim=limits[0], ylim=limits[1], zlim=limits[2], xlabel="x (m)", ylabel="y (m)", zlabel="z (m)")
    ax.set_box_aspect(np.ptp(limits, axis=1), zoom=1.25)  # metres the same length on every axis
    ax.view_init(elev=22, azim=-60)
    ax.tick_params(labelsize=6)
    ax.set_title(title, fontsize=8)


def _caption(episode: Episode, frame: int) -> str:
    forward = episode.centers[frame, 0, 0] - episode.centers[0, 0, 0]
    return f"generation {episode.generation}  t = {episode.times[frame]:.2f} s  body x {forward:+.3f} m"


def filmstrip(episode: Episode, out: Path, frames: int = 6, dpi: int = 120) -> list[int]:
    """A PNG of ``frames`` evenly spaced control steps side by side (first and last included)."""
    picked = sorted(set(np.linspace(0, episode.frames - 1, min(frames, episode.frames)).round().astype(int)))
    limits = _limits(episode)
    fig = plt.figure(figsize=(3.2 * len(picked), 3.4))
    for i, frame in enumerate(picked, start=1):
        draw(fig.add_subplot(1, len(picked), i, projection="3d"), episode, frame, limits,
             f"t = {episode.times[frame]:.2f} s, x {episode.centers[frame, 0, 0] - episode.centers[0, 0, 0]:+.3f} m")
    fig.suptitle(f"generation {episode.generation}: the recorded episode, {len(picked)} of {episode.frames} frames")
    fig.savefig(out, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return picked


def movie(episode: Episode, out: Path, fps: float, dpi: int = 100) -> int:
    """A GIF (Pillow) or MP4 (ffmpeg) with one frame per control step; returns the frame count."""
    if out.suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise RenderError(f"{out}: an .mp4 needs ffmpeg on PATH (e.g. apt-get install ffmpeg); "
                              "a .gif needs only Pillow: --out gait.gif")
        writer = animation.FFMpegWriter(fps=fps)
    else:
        writer = animation.PillowWriter(fps=fps)
    limits = _limits(episode)
    fig = plt.figure(figsize=(6.4, 4.8))
    ax = fig.add_subplot(projection="3d")
    with writer.saving(fig, str(out), dpi):
        for frame in range(episode.frames):
            draw(ax, episode, frame, limits, _caption(episode, frame))
            writer.grab_frame()
    plt.close(fig)
    return episode.frames


def pick(episodes: dict[int, Episode], generation: int | None) -> Episode:
    """The episode of ``generation`` (default: the last recorded one)."""
    if generation is None:
        return episodes[max(episodes)]
    if generation not in episodes:
        raise RenderError(f"generation {generation} is not recorded; recorded: {', '.join(map(str, episodes))} "
                          "(record.every sets which generations a run records)")
    return episodes[generation]


def real_time_fps(episode: Episode) -> float:
    """Frames per second that play the episode at its own speed (one frame per control step)."""
    steps = np.diff(episode.times)
    return float(1.0 / np.median(steps)) if len(steps) and np.median(steps) > 0 else 10.0


def render(episode: Episode, out: Path, frames: int = 6, fps: float | None = None) -> dict:
    """Write ``out`` (.png filmstrip, .gif or .mp4) from ``episode``; say what was written."""
    out = Path(out)
    if out.suffix not in FORMATS:
        raise RenderError(f"{out}: unknown format {out.suffix or '(none)'}; give a .png, .gif or .mp4 file")
    fps = real_time_fps(episode) if fps is None else fps
    if out.suffix == ".png":
        shown = len(filmstrip(episode, out, frames))
    else:
        shown = movie(episode, out, fps)
    return {"path": out, "generation": episode.generation, "frames": shown, "of": episode.frames,
            "seconds": float(episode.times[-1] - episode.times[0]), "fps": fps}
