"""Write a run's ``recording.rrd`` with rerun-sdk 0.41 (pinned: its API changes between minors).

Layout of the recording:

- timeline ``generation``: scalars ``fitness/best``, ``fitness/median`` and the morphology's
  growth quantity ``body/<name>`` (the legged family's ``body/leg_length_m``) every generation.
- ``world/ground``: a static flat box.
- ``episode/links``, ``episode/front_path``: the best individual's episode of each recorded
  generation, one ``Boxes3D`` per control step holding every link (one entity for all links
  is ~7x smaller than an entity per link), logged on both timelines: ``generation`` = g and
  ``sim_time`` = the episode's time. Scrubbing ``generation`` shows the body of each recorded
  generation (its legs growing); ``sim_time`` plays the latest recorded episode and each
  earlier one under ``episodes/g<NNNN>/links`` (toggle them in the viewer);
  ``episode/slides``: each prismatic joint's slide at every control step (``slides.py``),
  for a body that has one.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr

from morphdev.body import Body
from morphdev.recorder import Recorder
from morphdev.simulator import Trajectory

from .slides import slides

LINK_COLOURS = {"body": (90, 140, 220), "coxa": (230, 120, 60), "femur": (230, 180, 60), "tibia": (200, 60, 60)}
SLIDE_COLOUR = (60, 60, 60)  # a prismatic joint's slide (slides.py)


def link_colours(link_names) -> list[tuple[int, int, int]]:
    """Each link's colour by its name's ending (body, coxa, femur, tibia; grey otherwise)."""
    return [_colour(name) for name in link_names]


def _colour(link_name: str) -> tuple[int, int, int]:
    for key, colour in LINK_COLOURS.items():
        if link_name.endswith(key):
            return colour
    return (160, 160, 160)


class RerunRecorder(Recorder):
    """Streams to ``<run dir>/<file>``; an existing file (a resumed run) is kept under a new name."""

    def __init__(self, config, run_dir: Path, names: dict[str, str]):
        super().__init__(config, run_dir, names)
        self.path = self.run_dir / config.file
        if self.path.exists():
            k = 1
            while (kept := self.path.with_name(f"{self.path.stem}.before-resume-{k}{self.path.suffix}")).exists():
                k += 1
            self.path.rename(kept)
        self.rec = rr.RecordingStream(application_id="morphdev", recording_id=str(self.run_dir.resolve()))
        self.rec.save(str(self.path))
        self.rec.log("world/ground", rr.Boxes3D(centers=[[0.0, 0.0, -0.005]], half_sizes=[[3.0, 1.0, 0.005]],
                                                colors=[(200, 200, 200)], fill_mode="solid"), static=True)

    def wants(self, generation: int, last: bool) -> bool:
        return last or generation % self.config.every == 0

    def generation(self, row: dict) -> None:
        self.rec.reset_time()
        self.rec.set_time("generation", sequence=int(row["generation"]))
        self.rec.log("fitness/best", rr.Scalars(float(row["best"])))
        self.rec.log("fitness/median", rr.Scalars(float(row["median"])))
        if self.quantity is not None:
            self.rec.log(f"body/{self.quantity.name}", rr.Scalars(float(row[self.quantity.name])))

    def episode(self, generation: int, body: Body, trajectory: Trajectory) -> None:
        sizes = {link.name: np.asarray(link.size) / 2 for link in body.links}
        half = np.array([sizes[name] for name in trajectory.link_names])
        colours = link_colours(trajectory.link_names)
        frames, links = trajectory.positions.shape[:2]
        # rerun wants quaternions as (x, y, z, w); the trajectory stores (w, x, y, z).
        quats = trajectory.quaternions[..., [1, 2, 3, 0]].reshape(-1, 4)
        # The whole episode in one columnar send per entity (one row per control step):
        # ~10x cheaper than a log call per frame, and the same rows in the file.
        indexes = [rr.TimeColumn("generation", sequence=np.full(frames, generation)),
                   rr.TimeColumn("sim_time", duration=np.asarray(trajectory.times, dtype=float))]
        boxes = rr.Boxes3D.columns(
            centers=trajectory.positions.reshape(-1, 3), half_sizes=np.tile(half, (frames, 1)), quaternions=quats,
            colors=np.tile(np.asarray(colours, dtype=np.uint8), (frames, 1)),
            fill_mode=np.full(frames * links, rr.components.FillMode.Solid),
        ).partition(np.full(frames, links))
        self.rec.send_columns("episode/links", indexes=indexes, columns=boxes)
        self.rec.send_columns(f"episodes/g{generation:04d}/links", indexes=indexes, columns=boxes)
        segments = slides(body, trajectory)  # the prismatic joints' travel, which boxes alone do not show
        if segments.shape[1]:
            lines = rr.LineStrips3D.columns(strips=list(segments.reshape(-1, 2, 3)),
                                            colors=np.tile(np.array([SLIDE_COLOUR], dtype=np.uint8),
                                                           (frames * segments.shape[1], 1)))
            self.rec.send_columns("episode/slides", indexes=indexes, columns=lines.partition(
                np.full(frames, segments.shape[1])))
        paths = rr.LineStrips3D.columns(strips=[trajectory.front[: t + 1] for t in range(frames)],
                                        colors=np.tile(np.array([[20, 160, 60]], dtype=np.uint8), (frames, 1)))
        self.rec.send_columns("episode/front_path", indexes=indexes, columns=paths)

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()
