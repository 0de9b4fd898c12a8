"""pybullet imported without its build banner.

pybullet's C module prints ``pybullet build time: <date>`` to the process's standard error
when it is first imported: once in every process that builds a simulator, so a pool of
workers printed it once per worker before the first generation. The banner says nothing a
run needs (summary.json records pybullet's version), so the import runs with file
descriptor 2 pointed at the null device; an import that fails still raises its exception.
"""
from __future__ import annotations

import contextlib
import ctypes
import os
import sys


def pybullet_module():
    """The ``pybullet`` module, imported now (quietly) if it was not yet."""
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    with _stderr_silenced():
        import pybullet
    return pybullet


@contextlib.contextmanager
def _stderr_silenced():
    """File descriptor 2 to the null device in the block (Python's and C's output alike)."""
    with contextlib.suppress(AttributeError, ValueError, OSError):
        sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:  # no standard error at all: nothing to silence
        yield
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 2)
        try:
            yield
        finally:
            _flush_c_streams()
            os.dup2(saved, 2)
    finally:
        os.close(null)
        os.close(saved)


def _flush_c_streams() -> None:
    """``fflush(NULL)``: anything C buffered while the descriptor pointed at the null device
    goes there, not to the terminal later."""
    with contextlib.suppress(OSError, AttributeError, TypeError):
        ctypes.CDLL(None).fflush(None)
