"""Run numpy's OpenBLAS with a given number of threads for one call (pycma's eigh).

Measured here (2 shared cores, torch imported): ``numpy.linalg.eigh`` of a 184 x 184
covariance took ~370 ms with OpenBLAS's default threads and ~3 ms with one thread (320 x
320: ~1.7 s vs ~33 ms), because OpenBLAS's spinning threads fight torch's and the other
processes' for the cores. So the CMA-ES learner runs pycma's ask and tell (eigendecomposition, sampling,
covariance update) with ``learner.blas_threads`` OpenBLAS threads (default 1), restoring
the previous count after.
Single-threaded LAPACK is also the reproducible choice: the result cannot depend on how the
work was split. Without an OpenBLAS library (e.g. numpy on MKL) this is a no-op.
"""
from __future__ import annotations

import ctypes
from contextlib import contextmanager
from functools import lru_cache
from typing import Callable, Iterator

_PAIRS = (  # (setter, getter) as the numpy wheels' OpenBLAS builds name them
    ("scipy_openblas_set_num_threads64_", "scipy_openblas_get_num_threads64_"),
    ("scipy_openblas_set_num_threads", "scipy_openblas_get_num_threads"),
    ("openblas_set_num_threads64_", "openblas_get_num_threads64_"),
    ("openblas_set_num_threads", "openblas_get_num_threads"),
)


@lru_cache(maxsize=1)
def _openblas() -> tuple[Callable, Callable] | None:
    import numpy  # noqa: F401  (loads numpy's OpenBLAS)

    try:
        with open("/proc/self/maps") as maps:
            paths = sorted({line.split()[-1] for line in maps if "openblas" in line.lower() and "/" in line})
    except OSError:  # not Linux
        return None
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for setter, getter in _PAIRS:
            if hasattr(lib, setter) and hasattr(lib, getter):
                get = getattr(lib, getter)
                get.restype = ctypes.c_int
                return getattr(lib, setter), get
    return None


@contextmanager
def blas_threads(n: int | None) -> Iterator[None]:
    """OpenBLAS uses ``n`` threads inside the block (``None``: leave it alone)."""
    api = _openblas() if n else None
    if api is None:
        yield
        return
    set_threads, get_threads = api
    before = get_threads()
    set_threads(int(n))
    try:
        yield
    finally:
        set_threads(before)

