"""Draw an episode's boxes with matplotlib (Agg: no display, no GL): a PNG filmstrip, a GIF
(Pillow, which matplotlib depends on) or an MP4 (ffmpeg: the system's, else the one the
``imageio-ffmpeg`` wheel ships).

Every frame is one control step of the episode, as ``recording.rrd`` holds it (``reader.py``)
or as a simulator's trajectory gives it (:func:`episode_from_trajectory`): the same boxes,
poses and colours the rerun viewer shows, and each prismatic joint's slide (``slides.py``),
so that a tibia lowered by the growth hangs from its femur. The camera frames the robot: it
follows the body, its window the robot's largest extent over the episode and a margin,
every axis at the same scale; the body's track on the ground shows how far it has come.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; a cluster node has no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

from .reader import Episode  # noqa: E402

FORMATS = (".png", ".gif", ".mp4")
# the 8 corners of a unit box (signs of the half sizes) and its 6 faces as corner indices
_SIGNS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
_FACES = np.array([[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]])
_PATH_COLOUR = (20 / 255, 160 / 255, 60 / 255)  # the recorder's front path colour
_SLIDE_COLOUR = (60 / 255, 60 / 255, 60 / 255)  # the recorder's slide colour
#: Free space around the robot in the camera's window (m), and the least height it shows.
MARGIN = 0.03
MIN_HEIGHT = 0.12


class RenderError(ValueError):
    """A request the recording cannot satisfy (an unrecorded generation, no ffmpeg for .mp4)."""


def corners(episode: Episode, frame: int) -> np.ndarray:
    """World corners [links, 8, 3] of every box at ``frame``."""
    rot = Rotation.from_quat(episode.quaternions[frame]).as_matrix()  # rerun's (x, y, z, w), scipy's order
    local = _SIGNS[None] * episode.half_sizes[frame][:, None, :]
    return episode.centers[frame][:, None, :] + np.einsum("lij,lkj->lki", rot, local)


def extent(episode: Episode) -> np.ndarray:
    """The robot's largest size along x, y and z over the episode (m): [3]."""
    sizes = [np.ptp(corners(episode, t).reshape(-1, 3), axis=0) for t in range(episode.frames)]
    return np.max(sizes, axis=0)


def window(episode: Episode, frame: int, size: np.ndarray | None = None) -> np.ndarray:
    """[3, 2] axis limits that frame the robot at ``frame``: centred on its boxes in x and y,
    ``size`` (default: its :func:`extent`) plus :data:`MARGIN` on each side, the ground to
    above its highest point in z."""
    size = extent(episode) if size is None else size
    pts = corners(episode, frame).reshape(-1, 3)
    mid = (pts.min(0) + pts.max(0)) / 2
    half = size / 2 + MARGIN
    top = max(float(pts[:, 2].max()) + MARGIN, size[2] + MARGIN, MIN_HEIGHT)
    return np.array([[mid[0] - half[0], mid[0] + half[0]], [mid[1] - half[1], mid[1] + half[1]], [0.0, top]])


#: How far the 3D box is drawn into its panel: one panel alone (a GIF, MP4 or a one-frame PNG)
#: is drawn closer than panels side by side, whose labels would overlap their neighbours'.
ZOOM_ALONE, ZOOM_SIDE_BY_SIDE = 1.25, 1.1


def draw(ax, episode: Episode, frame: int, limits: np.ndarray, title: str = "", zoom: float = ZOOM_ALONE) -> None:
    """Draw ``frame`` into the 3D axes ``ax``: ground, the body's track so far, the boxes and
    the prismatic joints' slides, inside ``limits`` (:func:`window`)."""
    ax.cla()
    # mplot3d orders whole collections by their mean depth, which puts the large ground over
    # the boxes standing on it; drawn in the order given, the ground stays below
    ax.computed_zorder = False
    (x0, x1), (y0, y1), _ = limits
    ground = [[(x0, y0, 0), (x1, y0, 0), (x1, y1, 0), (x0, y1, 0)]]
    ax.add_collection3d(Poly3DCollection(ground, facecolors=(0.88, 0.88, 0.88, 1.0), edgecolors="none", zorder=0))
    path = episode.centers[: frame + 1, 0].copy()
    path[:, 2] = 0.0  # the body's track on the ground
    # mplot3d draws past its axes' limits: the track is cut to the window
    inside = (path[:, 0] >= x0) & (path[:, 0] <= x1) & (path[:, 1] >= y0) & (path[:, 1] <= y1)
    path = path[inside]
    if len(path) > 1:
        ax.add_collection3d(Line3DCollection([path], colors=[_PATH_COLOUR], linewidths=1.5, zorder=1))
    faces = corners(episode, frame)[:, _FACES].reshape(-1, 4, 3)
    colours = np.repeat(episode.colors[frame] / 255.0, len(_FACES), axis=0)
    ax.add_collection3d(Poly3DCollection(faces, facecolors=colours, edgecolors=(0.2, 0.2, 0.2, 0.6),
                                         linewidths=0.3, zorder=2))
    if episode.slides is not None and episode.slides.shape[1]:
        ax.add_collection3d(Line3DCollection(list(episode.slides[frame]), colors=[_SLIDE_COLOUR], linewidths=2.5,
                                             zorder=3))
    ax.set(xlim=limits[0], ylim=limits[1], zlim=limits[2], xlabel="x (m)", ylabel="y (m)", zlabel="z (m)")
    ax.set_box_aspect(np.ptp(limits, axis=1), zoom=zoom)  # metres the same length on every axis
    ax.view_init(elev=22, azim=-60)
    ax.tick_params(labelsize=6)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(4))
    ax.set_title(title, fontsize=8)


def _caption(episode: Episode, frame: int) -> str:
    forward = episode.centers[frame, 0, 0] - episode.centers[0, 0, 0]
    return f"generation {episode.generation}  t = {episode.times[frame]:.2f} s  body x {forward:+.3f} m"


def filmstrip(episode: Episode, out: Path, frames: int = 6, dpi: int = 120, title: str | None = None) -> list[int]:
    """A PNG of ``frames`` evenly spaced control steps side by side (first and last included);
    ``title`` above them (default: which generation's recorded episode)."""
    picked = sorted(set(np.linspace(0, episode.frames - 1, min(frames, episode.frames)).round().astype(int)))
    size = extent(episode)
    fig = plt.figure(figsize=(4.0 * len(picked), 3.6))
    for i, frame in enumerate(picked, start=1):
        draw(fig.add_subplot(1, len(picked), i, projection="3d"), episode, frame, window(episode, frame, size),
             f"t = {episode.times[frame]:.2f} s, x {episode.centers[frame, 0, 0] - episode.centers[0, 0, 0]:+.3f} m",
             zoom=ZOOM_ALONE if len(picked) == 1 else ZOOM_SIDE_BY_SIDE)
    fig.suptitle(title or f"generation {episode.generation}: the recorded episode, {len(picked)} of {episode.frames} "
                          "frames")
    fig.savefig(out, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return picked


def movie(episode: Episode, out: Path, fps: float, dpi: int = 100) -> int:
    """A GIF (Pillow) or MP4 (ffmpeg) with one frame per control step; returns the frame count."""
    if out.suffix == ".mp4":
        use_ffmpeg(out)
        writer = animation.FFMpegWriter(fps=fps)
    else:
        writer = animation.PillowWriter(fps=fps)
    size = extent(episode)
    fig = plt.figure(figsize=(6.4, 4.8))
    ax = fig.add_subplot(projection="3d")
    with writer.saving(fig, str(out), dpi):
        for frame in range(episode.frames):
            draw(ax, episode, frame, window(episode, frame, size), _caption(episode, frame))
            writer.grab_frame()
    plt.close(fig)
    return episode.frames


def use_ffmpeg(out: Path) -> None:
    """Point matplotlib at an ffmpeg: the system's (on PATH), else the one ``imageio-ffmpeg``
    ships in its wheel; RenderError (one line) if there is neither."""
    if animation.writers.is_available("ffmpeg"):
        return
    try:
        import imageio_ffmpeg

        matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as err:
        raise RenderError(f"{out}: an .mp4 needs ffmpeg: pip install 'morphdev[video]' (the imageio-ffmpeg wheel "
                          f"ships one) or a system ffmpeg on PATH ({type(err).__name__}); a .gif needs only "
                          "Pillow: --out gait.gif") from None
    if not animation.writers.is_available("ffmpeg"):
        raise RenderError(f"{out}: the ffmpeg of imageio-ffmpeg ({matplotlib.rcParams['animation.ffmpeg_path']}) "
                          "does not run here; install a system ffmpeg, or write a .gif")


def episode_from_trajectory(body, trajectory, generation: int = 0) -> Episode:
    """The episode a recorder would store of ``trajectory`` (a simulator's, of ``body``), to draw
    it without a recording (``python -m morphdev.check``, ``replay --video``)."""
    from .recorder import link_colours
    from .slides import slides

    frames = len(trajectory.times)
    sizes = {link.name: np.asarray(link.size, dtype=float) / 2 for link in body.links}
    half = np.array([sizes[name] for name in trajectory.link_names])
    colours = np.array([(*c, 255) for c in link_colours(trajectory.link_names)], dtype=np.uint8)
    return Episode(
        generation=generation, times=np.asarray(trajectory.times, dtype=float),
        centers=np.asarray(trajectory.positions, dtype=float), half_sizes=np.tile(half, (frames, 1, 1)),
        quaternions=np.asarray(trajectory.quaternions, dtype=float)[..., [1, 2, 3, 0]],  # (w,x,y,z) -> rerun's
        colors=np.tile(colours, (frames, 1, 1)), slides=slides(body, trajectory))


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


def render(episode: Episode, out: Path, frames: int = 6, fps: float | None = None, title: str | None = None) -> dict:
    """Write ``out`` (.png filmstrip, .gif or .mp4) from ``episode``; say what was written
    (``title``: a filmstrip's, see :func:`filmstrip`)."""
    out = Path(out)
    if out.suffix not in FORMATS:
        raise RenderError(f"{out}: unknown format {out.suffix or '(none)'}; give a .png, .gif or .mp4 file")
    fps = real_time_fps(episode) if fps is None else fps
    if out.suffix == ".png":
        shown = len(filmstrip(episode, out, frames, title=title))
    else:
        shown = movie(episode, out, fps)
    return {"path": out, "generation": episode.generation, "frames": shown, "of": episode.frames,
            "seconds": float(episode.times[-1] - episode.times[0]), "fps": fps}
