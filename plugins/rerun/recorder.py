"""Write a run's ``recording.rrd`` with rerun-sdk 0.41 (pinned: its API changes between minors).

Layout of the recording:

- timeline ``generation``: scalars ``fitness/best``, ``fitness/median``, ``body/leg_length_m``
  every generation.
- ``world/ground``: a static flat box.
- ``episode/links``, ``episode/front_path``: the best individual's episode of each recorded
  generation, one ``Boxes3D`` per control step holding every link (one entity for all links
  is ~7x smaller than an entity per link), logged on both timelines: ``generation`` = g and
  ``sim_time`` = the episode's time. Scrubbing ``generation`` shows the body of each recorded
  generation (its legs growing); ``sim_time`` plays the latest recorded episode and each
  earlier one under ``episodes/g<NNNN>/links`` (toggle them in the viewer).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr

from morphdev.body import Body
from morphdev.recorder import Recorder
from morphdev.simulator import Trajectory

LINK_COLOURS = {"body": (90, 140, 220), "coxa": (230, 120, 60), "femur": (230, 180, 60), "tibia": (200, 60, 60)}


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
        self.rec.log("body/leg_length_m", rr.Scalars(float(row["leg_length_m"])))

    def episode(self, generation: int, body: Body, trajectory: Trajectory) -> None:
        sizes = {link.name: np.asarray(link.size) / 2 for link in body.links}
        half = np.array([sizes[name] for name in trajectory.link_names])
        colours = [_colour(name) for name in trajectory.link_names]
        # rerun wants quaternions as (x, y, z, w); the trajectory stores (w, x, y, z).
        quats = trajectory.quaternions[..., [1, 2, 3, 0]]
        for t, time_s in enumerate(trajectory.times):
            self.rec.reset_time()
            self.rec.set_time("generation", sequence=generation)
            self.rec.set_time("sim_time", duration=float(time_s))
            boxes = rr.Boxes3D(centers=trajectory.positions[t], half_sizes=half, quaternions=quats[t],
                               colors=colours, fill_mode="solid")
            self.rec.log("episode/links", boxes)
            self.rec.log(f"episodes/g{generation:04d}/links", boxes)
            self.rec.log("episode/front_path", rr.LineStrips3D([trajectory.front[: t + 1]], colors=[(20, 160, 60)]))

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()
