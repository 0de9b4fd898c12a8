"""Read a run's ``recording.rrd`` back with rerun's own reader (``rerun.chunk.RrdReader``).

rerun-sdk 0.41 has no ``rerun.dataframe`` any more; its query API (``ChunkStore.reader``)
needs DataFusion, which morphdev does not depend on. The chunk API reads the file's chunks
as Arrow record batches with no extra dependency, which is all a recorded episode needs:
one row per control step of ``/episode/links`` (the layout is in ``recorder.py``).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
from rerun.chunk import RrdReader

LINKS = "/episode/links"
SLIDES = "/episode/slides"


@dataclass
class Episode:
    """One recorded episode: every link's box at every control step (t = 0 is the start pose).

    ``centers[t, l]`` and ``half_sizes[t, l]`` are in metres, ``quaternions[t, l]`` is
    (x, y, z, w) as rerun stores it, ``colors[t, l]`` is RGBA in 0..255, ``times[t]`` in s.
    """

    generation: int
    times: np.ndarray  # [T]
    centers: np.ndarray  # [T, L, 3]
    half_sizes: np.ndarray  # [T, L, 3]
    quaternions: np.ndarray  # [T, L, 4]
    colors: np.ndarray  # [T, L, 4] uint8
    #: [T, S, 2, 3]: each prismatic joint's slide (m; ``slides.py``); none in a recording
    #: written before recordings kept them.
    slides: np.ndarray | None = None

    @property
    def frames(self) -> int:
        return len(self.times)


def _per_row(column: pa.Array, width: int) -> np.ndarray:
    """A ``list<fixed_size_list<float>[width]>`` column as [rows, links, width]; every row must hold
    the same number of links (one box per link of the body)."""
    links = pc.list_value_length(column).to_numpy(zero_copy_only=False)
    if len(links) == 0 or np.any(links != links[0]):
        raise ValueError(f"{LINKS}: rows with different numbers of boxes ({sorted(set(links.tolist()))})")
    flat = column.flatten()
    values = flat.flatten() if width > 1 else flat
    return values.to_numpy(zero_copy_only=False).reshape(len(links), int(links[0]), width)


def _colors(column: pa.Array, shape: tuple[int, int]) -> np.ndarray:
    """rerun's packed 0xRRGGBBAA colours as [rows, links, 4] uint8."""
    packed = column.flatten().to_numpy(zero_copy_only=False).astype(np.uint32).reshape(shape)
    return np.stack([(packed >> s) & 0xFF for s in (24, 16, 8, 0)], axis=-1).astype(np.uint8)


def read_episodes(path: str | Path) -> dict[int, Episode]:
    """Every episode in ``path`` by generation (a run's recording, or a replay's ``replay-*.rrd``).

    Raises ``ValueError`` if the file holds no episode (``record=false`` writes no file at all;
    a run killed before its first recorded generation has curves only).
    """
    batches = [chunk.to_record_batch() for chunk in RrdReader(path).stream().filter(content=LINKS)]
    batches = [b for b in batches if b.num_rows]
    if not batches:
        raise ValueError(f"{path}: holds no recorded episode ({LINKS} is empty)")
    columns = ["generation", "sim_time", "Boxes3D:centers", "Boxes3D:half_sizes", "Boxes3D:quaternions",
               "Boxes3D:colors"]
    table = pa.Table.from_batches([b.select(columns) for b in batches]).combine_chunks()
    generation = table.column("generation").to_numpy()
    # sim_time is a duration in ns; as float seconds it sorts and prints as the episode's clock
    times = pc.cast(table.column("sim_time"), pa.int64()).to_numpy() / 1e9
    centers = _per_row(table.column("Boxes3D:centers").combine_chunks(), 3)
    half = _per_row(table.column("Boxes3D:half_sizes").combine_chunks(), 3)
    quats = _per_row(table.column("Boxes3D:quaternions").combine_chunks(), 4)
    colors = _colors(table.column("Boxes3D:colors").combine_chunks(), centers.shape[:2])
    slides = _read_slides(path)
    episodes = {}
    for g in sorted(set(generation.tolist())):
        rows = np.flatnonzero(generation == g)
        rows = rows[np.argsort(times[rows], kind="stable")]
        mine = slides.get(int(g))
        if mine is not None and not np.array_equal(mine[0], times[rows]):
            mine = None  # not one slide row per frame: drawn without
        episodes[int(g)] = Episode(int(g), times[rows], centers[rows], half[rows], quats[rows], colors[rows],
                                   None if mine is None else mine[1])
    return episodes


def _read_slides(path) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """``/episode/slides`` by generation: (times [T], slides [T, S, 2, 3]), in time order."""
    batches = [chunk.to_record_batch() for chunk in RrdReader(path).stream().filter(content=SLIDES)]
    batches = [b.select(["generation", "sim_time", "LineStrips3D:strips"]) for b in batches if b.num_rows]
    if not batches:
        return {}
    table = pa.Table.from_batches(batches).combine_chunks()
    generation = table.column("generation").to_numpy()
    times = pc.cast(table.column("sim_time"), pa.int64()).to_numpy() / 1e9
    strips = table.column("LineStrips3D:strips").combine_chunks()
    per_row = pc.list_value_length(strips).to_numpy(zero_copy_only=False)
    points = strips.flatten().flatten().flatten().to_numpy(zero_copy_only=False)
    if len(per_row) == 0 or np.any(per_row != per_row[0]) or points.size != len(per_row) * per_row[0] * 6:
        return {}
    segments = points.reshape(len(per_row), int(per_row[0]), 2, 3)
    out = {}
    for g in sorted(set(generation.tolist())):
        rows = np.flatnonzero(generation == g)
        rows = rows[np.argsort(times[rows], kind="stable")]
        out[int(g)] = (times[rows], segments[rows])
    return out
