"""individuals.parquet: every individual of every generation of a run, as a columnar file.

One row per individual and generation: ``generation``, ``individual`` (its position in the
generation), ``id`` and ``parents`` (the learner's genome ids; parents empty for an individual
made from nothing, null where unknown), ``species``, ``fitness`` (m), ``unstable`` (its episode
blew up), then the learner's genome as plain data (:meth:`morphdev.learner.Learner.individuals`:
NEAT's ``nodes`` and ``links`` as lists of structs, CMA-ES's ``params``, any evolved
``development_genes``). The file's metadata says how the parents are known (``parents``:
recorded, derived or none; :data:`morphdev.learner.PARENTS`) and which learner wrote it.

How it is written, and why so. While a run runs, each generation is one small parquet file
of its own, ``individuals/generation-<g>.parquet``, written by the run's writer thread in the
generation's batch after best.json and before checkpoint.json (temp file, fsync, rename): the
checkpoint stays the commit point, as for history.csv. A generation's part is written once
and never touched again, so a generation costs the same at generation 300 as at 3 (rewriting
one growing file every generation would cost the run the square of its length), and a part
is never seen half-written. After ``kill -9`` a part may exist for the generation after the
checkpoint: readers (:func:`read_table`) skip it, and the resumed run removes it before it
repeats that generation. When the run finishes, the parts are merged into one file,
``individuals.parquet`` (temp file, fsync, rename; then the parts are removed), which is what
``read_parquet('<sweep>/**/individuals.parquet')`` finds. pyarrow is imported only here,
when a run writes or a reader reads.
"""
from __future__ import annotations

import contextlib
import os
import re
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from .hookspecs import hookimpl
from .learner import PARENTS, Genes, Individuals
from .rundir import WriteFailed

FILE = "individuals.parquet"
PARTS = "individuals"
FORMAT = "1"
_PART = re.compile(r"generation-(\d+)\.parquet$")
_GENERATION = re.compile(r'"generation":\s*(-?\d+)')


def part_path(run_dir: Path, generation: int) -> Path:
    """The file of one generation's individuals while the run runs."""
    return Path(run_dir) / PARTS / f"generation-{generation:06d}.parquet"


def parts(run_dir: Path) -> dict[int, Path]:
    """The run's per-generation parts: generation -> file."""
    folder = Path(run_dir) / PARTS
    if not folder.is_dir():
        return {}
    found = {}
    for path in folder.iterdir():
        m = _PART.fullmatch(path.name)
        if m:
            found[int(m.group(1))] = path
    return dict(sorted(found.items()))


def committed_generation(run_dir: Path) -> int | None:
    """The last generation checkpoint.json has committed (None: the run has no checkpoint)."""
    path = Path(run_dir) / "checkpoint.json"
    try:
        with open(path) as fh:  # the generation is near the start: no need to parse a big file
            m = _GENERATION.search(fh.read(1024))
    except OSError:
        return None
    return int(m.group(1)) if m else None


def available() -> bool:
    """Whether pyarrow, which writes and reads the file, is installed."""
    import importlib.util

    return importlib.util.find_spec("pyarrow") is not None


def table(generation: int, fitness: np.ndarray, unstable: np.ndarray, found: Individuals | None,
          learner: str, parents: str):
    """One generation's rows as a pyarrow Table (``found``: the learner's :class:`Individuals`)."""
    import pyarrow as pa

    n = len(fitness)
    if found is not None:
        for name in ("ids", "parents", "species"):
            got = getattr(found, name)
            if got is not None and len(got) != n:
                raise RuntimeError(f"the learner's individuals have {len(got)} {name} for {n} candidates")
    known = found is not None
    columns = {
        "generation": pa.array(np.full(n, generation), pa.int32()),
        "individual": pa.array(np.arange(n), pa.int32()),
        "id": pa.array(found.ids, pa.int64()) if known else pa.nulls(n, pa.int64()),
        "parents": pa.array(found.parents, pa.list_(pa.int64())) if known else pa.nulls(n, pa.list_(pa.int64())),
        "species": (pa.array(found.species, pa.int64()) if known and found.species is not None
                    else pa.nulls(n, pa.int64())),
        "fitness": pa.array(np.asarray(fitness, dtype=float), pa.float64()),
        "unstable": pa.array(np.asarray(unstable, dtype=bool), pa.bool_()),
    }
    if known:
        genome = found.genome() if callable(found.genome) else found.genome
        for name, value in genome.items():
            columns[name] = _genes(value) if isinstance(value, Genes) else _vectors(value)
    parents = parents if known else "unknown"  # a learner that gives no individuals
    meta = {"morphdev.individuals": FORMAT, "learner": learner, "parents": parents,
            "parents_meaning": PARENTS.get(parents, "not given by the learner")}
    return pa.table(columns).replace_schema_metadata(meta)


def _vectors(rows: list) -> Any:
    """One list of numbers per individual -> list<double>."""
    import pyarrow as pa

    return pa.array([None if r is None else [float(v) for v in r] for r in rows], pa.list_(pa.float64()))


def _genes(genes: Genes) -> Any:
    """:class:`Genes` -> list<struct<fields>>, built column by column (no dict per gene)."""
    import pyarrow as pa

    sizes = [len(r) for r in genes.rows]
    flat = [g for r in genes.rows for g in r]
    values = list(zip(*flat)) if flat else [() for _ in genes.fields]
    children = [pa.array(list(v)) for v in values]
    if not flat:  # no gene at all this generation: the fields' types are not known
        children = [pa.array([], pa.null()) for _ in genes.fields]
    structs = pa.StructArray.from_arrays(children, names=list(genes.fields))
    offsets = pa.array(np.concatenate([[0], np.cumsum(sizes)]).astype(np.int32), pa.int32())
    return pa.ListArray.from_arrays(offsets, structs)


def write_part(path: Path, tbl) -> None:
    """Write one generation's table atomically and durably; WriteFailed leaves nothing new."""
    import pyarrow.parquet as pq

    path.parent.mkdir(exist_ok=True)
    _write(path, tbl, pq)


def _write(path: Path, tbl, pq) -> None:
    tmp = path.with_name(path.name + ".tmp")
    try:
        pq.write_table(tbl, tmp, compression="zstd")
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except OSError as err:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise WriteFailed(path, err) from None


def read_table(run_dir: Path, columns: list[str] | None = None):
    """A run's individuals as one pyarrow Table, those of its committed generations only.

    Reads the merged file of a finished run and any per-generation parts of a run still
    running or stopped; a part of a generation after the checkpoint (a generation being
    written when the run was killed) is left out. FileNotFoundError if the run has neither.
    """
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    run_dir = Path(run_dir)
    found = parts(run_dir)
    tables = []
    if (run_dir / FILE).exists():
        merged = pq.read_table(run_dir / FILE, columns=columns)
        if found:  # a merge cut short: its parts are the same rows
            keep = pc.invert(pc.is_in(merged["generation"], pa.array(list(found), pa.int32())))
            merged = merged.filter(keep)
        tables.append(merged)
    last = committed_generation(run_dir)
    tables += [pq.read_table(p, columns=columns) for g, p in found.items() if last is None or g <= last]
    if not tables:
        raise FileNotFoundError(f"{run_dir}: no {FILE} (nor {PARTS}/): a run of this morphdev writes it "
                                "(individuals=true)")
    out = pa.concat_tables(tables, promote_options="permissive") if len(tables) > 1 else tables[0]
    if last is not None:
        out = out.filter(pc.less_equal(out["generation"], last))
    return out.sort_by([("generation", "ascending"), ("individual", "ascending")])


def merge(run_dir: Path) -> Path | None:
    """Merge the run's parts (and an earlier merged file, e.g. of a run continued with more
    generations) into individuals.parquet, then remove the parts; None if there were none."""
    import pyarrow.parquet as pq

    run_dir = Path(run_dir)
    if not parts(run_dir):
        return None
    tbl = read_table(run_dir)
    meta = pq.read_schema(next(iter(parts(run_dir).values()))).metadata
    path = run_dir / FILE
    _write(path, tbl.replace_schema_metadata(meta), pq)
    shutil.rmtree(run_dir / PARTS, ignore_errors=True)
    return path


def drop_uncommitted(run_dir: Path, last_saved: int) -> None:
    """Remove the parts of generations after ``last_saved`` (a generation cut short by a kill):
    the resumed run writes them again."""
    for g, path in parts(run_dir).items():
        if g > last_saved:
            path.unlink()


class IndividualsFile:
    """The run's individuals.parquet, an output the core registers for a run with
    ``individuals=true`` (:mod:`morphdev.outputs` writes the run's other files)."""

    @hookimpl
    def morphdev_run_start(self, run) -> None:
        drop_uncommitted(run.path, run.last_saved)
        import pyarrow.parquet  # noqa: F401 - loaded once here, not by the first generation's write

    @hookimpl
    def morphdev_generation_save(self, generation: int, run) -> None:
        learner = run.learner
        give = getattr(learner, "individuals", None)  # a learner written before individuals has none
        found = give() if give is not None else None  # on the main thread: the learner as of this generation
        result = run.result
        name, parents = run.plan.names["learner"], getattr(learner, "parents", "none")
        path = part_path(run.path, generation)
        fitness, unstable = np.array(result.fitness, dtype=float), np.array(result.unstable, dtype=bool)

        def write() -> None:  # in the writer thread, before the checkpoint
            write_part(path, table(generation, fitness, unstable, found, name, parents))

        run.pending.writes.append(write)

    @hookimpl(tryfirst=True)
    def morphdev_run_end(self, run, summary: dict | None) -> None:
        if summary is not None:  # finished: one file (before summary.json says it is done)
            try:
                merge(run.path)
            except OSError as err:
                raise WriteFailed(run.path / FILE, err) from None
