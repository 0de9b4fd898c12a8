"""``python -m morphdev.render <run dir | file.rrd> [--out gait.gif|gait.png|gait.mp4] [--generation G]``.

Draws the best individual's recorded episode of one generation from the recording (a run's
``recording.rrd`` or a replay's ``replay-*.rrd``) without a display: a GIF or MP4 with a
frame per control step, or a PNG filmstrip; :func:`draw_trajectory` draws a simulator's
trajectory the same way without a recording (``replay --video``, ``python -m morphdev.check``).
A thin entry: reading the recording and drawing it live in the rerun plugin that writes it
(``plugins/rerun/reader.py``, ``render.py``), so that ``import morphdev`` loads neither rerun
nor matplotlib. Bad input is one line on stderr and exit code 2.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .exits import fail

EPILOG = """\
examples:
  python -m morphdev.render outputs/2025-01-01/12-00-00                  # <run dir>/gait-g<last>.gif
  python -m morphdev.render outputs/2025-01-01/12-00-00 --out gait.png --generation 0 --frames 8
  python -m morphdev.render outputs/2025-01-01/12-00-00/replay-pybullet.rrd --out replay.gif"""


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m morphdev.render", description=__doc__.split("\n\n")[1],
                                     epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("source", type=Path, help="a run directory (its recording.rrd) or an .rrd file")
    parser.add_argument("--out", type=Path, default=None,
                        help="output file: .gif (Pillow), .png (filmstrip) or .mp4 (ffmpeg: the system's or "
                             "imageio-ffmpeg's); "
                             "default <recording's folder>/gait-g<generation>.gif")
    parser.add_argument("--generation", type=int, default=None,
                        help="which recorded generation's episode (default: the last recorded)")
    parser.add_argument("--frames", type=int, default=6, help="frames in a PNG filmstrip (default 6)")
    parser.add_argument("--fps", type=float, default=None,
                        help="frames per second of a GIF/MP4 (default: real time, one frame per control step)")
    return parser.parse_args(argv)


def recording_of(source: Path) -> Path:
    """The .rrd file of ``source`` (a run directory or the file itself)."""
    if source.is_dir():
        from .rundir import sweep_instead_of_run

        sweep = sweep_instead_of_run(source)
        if sweep:
            fail(sweep)
        path = source / "recording.rrd"
        if not path.exists():
            fail(f"{source}: no recording.rrd (the run was made with record=false, or has not recorded yet)")
        return path
    if not source.exists():
        fail(f"{source}: no such file or directory")
    if source.suffix != ".rrd":
        fail(f"{source}: not a run directory or an .rrd file")
    return source


def check_out(out: Path) -> None:
    """Refuse (one line) an output file of a format the renderer does not write."""
    if Path(out).suffix not in (".png", ".gif", ".mp4"):
        fail(f"{out}: unknown format {Path(out).suffix or '(none)'}; give a .png, .gif or .mp4 file")


def _renderer():
    """The rerun plugin's reader and renderer (they need rerun-sdk and matplotlib)."""
    try:
        from morphdev_plugins.rerun import reader, render
    except ImportError as err:
        fail(f"drawing an episode needs rerun-sdk and matplotlib ({err.name} is missing): "
             "pip install 'morphdev[rerun,analysis]'")
    return reader, render


def draw_trajectory(body, trajectory, out: Path, frames: int = 6, fps: float | None = None,
                    generation: int = 0, title: str | None = None) -> dict:
    """Draw a simulator's trajectory of ``body`` into ``out`` (.png filmstrip with ``title``,
    .gif, .mp4) without a recording; bad input is one line (exit 2). Returns what was written."""
    _, render = _renderer()
    try:
        return render.render(render.episode_from_trajectory(body, trajectory, generation), Path(out), frames=frames,
                             fps=fps, title=title or "the replayed episode")
    except render.RenderError as err:
        fail(str(err))


def main(argv: list[str] | None = None) -> dict:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if args.frames < 1:
        fail(f"--frames {args.frames}: must be >= 1")
    if args.fps is not None and args.fps <= 0:
        fail(f"--fps {args.fps:g}: must be > 0")
    path = recording_of(args.source)
    reader, drawing = _renderer()  # the recording's layout belongs to the rerun plugin that writes it
    read_episodes, RenderError, pick, render = reader.read_episodes, drawing.RenderError, drawing.pick, drawing.render
    try:
        episodes = read_episodes(path)
        episode = pick(episodes, args.generation)
        out = args.out or path.parent / f"gait-g{episode.generation:04d}.gif"
        done = render(episode, out, frames=args.frames, fps=args.fps)
    except RenderError as err:
        fail(str(err))
    except ValueError as err:  # a file rerun cannot read, or one without an episode
        fail(f"{path}: {err}".splitlines()[0])
    recorded = ", ".join(map(str, episodes))
    what = f"{done['frames']} of {done['of']} frames" if out.suffix == ".png" else \
        f"{done['frames']} frames at {done['fps']:g} fps"
    print(f"{out}: generation {done['generation']} (recorded: {recorded}), {done['seconds']:.2f} s episode, {what}")
    return done


if __name__ == "__main__":
    main()
