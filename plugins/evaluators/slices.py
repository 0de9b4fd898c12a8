"""What the parallel evaluators share: contiguous slices and chunks, plain-data results, the failure."""
from __future__ import annotations

import numpy as np

from morphdev.simulator import BatchResult


class WorkerFailed(RuntimeError):
    """A worker (process or actor) died or timed out more often than the retries allow."""


def contiguous_slices(population: int, workers: int) -> list[tuple[int, int]]:
    """``workers`` contiguous (start, stop) slices covering ``range(population)``, none empty.

    Sizes differ by at most one (``np.array_split``'s rule), so a generation's wall time is
    the slowest slice's; fewer slices than workers when the population is smaller.
    """
    n = max(1, min(workers, population))
    out, start = [], 0
    for part in np.array_split(np.arange(population), n):
        out.append((start, start + len(part)))
        start += len(part)
    return out


def result_to_arrays(result: BatchResult) -> tuple[np.ndarray, ...]:
    """A batch result as numpy arrays (what crosses back from a worker): front start, front
    end, unstable, then the contacts and the root path, each None unless the simulator
    reports them (contacts) or the episode asked for it (root path)."""
    arrays = (np.asarray(result.front_start, dtype=float), np.asarray(result.front_end, dtype=float),
              np.asarray(result.unstable, dtype=bool))
    contacts = None if result.contacts is None else np.asarray(result.contacts, dtype=bool)
    root = None if result.root_path is None else np.asarray(result.root_path, dtype=float)
    return (*arrays, contacts, root)


def arrays_to_result(parts: list[tuple[np.ndarray, ...]]) -> BatchResult:
    """Join the slices' arrays, in slice order, into one :class:`BatchResult`."""
    contacts = [p[3] if len(p) > 3 else None for p in parts]
    roots = [p[4] if len(p) > 4 else None for p in parts]
    return BatchResult(
        front_start=np.concatenate([p[0] for p in parts]),
        front_end=np.concatenate([p[1] for p in parts]),
        unstable=np.concatenate([p[2] for p in parts]),
        contacts=np.concatenate(contacts) if parts and all(c is not None for c in contacts) else None,
        root_path=np.concatenate(roots) if parts and all(r is not None for r in roots) else None,
    )


def dispatch_chunks(population: int, workers: int, taper: int = 2) -> list[tuple[int, int]]:
    """Contiguous (start, stop) chunks covering ``range(population)`` in order, shrinking to one.

    The pool hands them out one at a time to whichever worker is free. Episodes differ in
    cost (their contacts), so equal halves leave one worker idle at the end; each chunk
    here is ``1/(taper * workers)`` of what is left, so the early ones are large (few round
    trips) and the last ones are single episodes: the workers finish within about one
    episode of each other. One worker gets everything in one chunk.
    """
    if workers <= 1:  # nobody to balance against: one call
        return [(0, population)]
    out, start = [], 0
    while start < population:
        size = max(1, -(-(population - start) // (taper * workers)))
        out.append((start, start + size))
        start += size
    return out or [(0, 0)]  # an empty population is still one (empty) call, as with slices
