"""The loop a pool worker process runs: rebuild the simulator from plain data, run chunks.

Kept apart from :mod:`.pool` and light to import, because every spawned worker imports it.
The protocol over the worker's pipe (each message a tuple of plain data and numpy arrays):

    worker -> main   ("ready", pid)                     once the simulator is built
    main -> worker   ("run", body, targets[S, K, A])    one chunk of a generation's episodes
    main -> worker   ("run", body, targets, growth)     ... with their growth plan (GrowthPlan.arrays())
    worker -> main   ("ok", (front_start, front_end, unstable))
    worker -> main   ("error", traceback text)          the simulator raised
    main -> worker   ("stop",)                          or EOF: leave the loop, exit

``body`` is the frozen :class:`~morphdev.body.Body` dataclass (tuples and floats, no plugin
object); the simulator keeps its compiled-model cache across generations.
"""
from __future__ import annotations

import os
import signal
import threading
import traceback
from multiprocessing.connection import Connection


def serve(conn: Connection, spec: dict) -> None:
    """Entry point of a worker process: ``spec`` is a SimulatorSpec as a dict."""
    # Ctrl-C reaches the whole process group; the main process stops the workers itself
    # (Evaluator.close), so a worker must not die half-way through a reply. The pool starts
    # the worker with SIGINT blocked (see pool._signals_deferred): ignore it before unblocking,
    # which drops a Ctrl-C that came while the worker was importing.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    _exit_with_parent()
    from morphdev.evaluator import SimulatorSpec
    from morphdev.simulator import GrowthPlan

    from .slices import result_to_arrays

    try:
        sim = SimulatorSpec(**spec).build()
    except Exception:
        _send(conn, ("error", traceback.format_exc()))
        return
    if not _send(conn, ("ready", os.getpid())):
        return
    try:
        while True:
            try:
                msg = conn.recv()
            except (EOFError, OSError):  # the main process is gone: exit, never linger
                break
            if msg[0] != "run":
                break
            body, targets = msg[1], msg[2]
            try:
                if len(msg) > 3:
                    result = sim.simulate_batch(body, targets, threads=1, growth=GrowthPlan.from_arrays(msg[3]))
                else:
                    result = sim.simulate_batch(body, targets, threads=1)
                reply = ("ok", result_to_arrays(result))
            except Exception:
                reply = ("error", traceback.format_exc())
            if not _send(conn, reply):
                break
    finally:
        sim.close()
        conn.close()


def _send(conn: Connection, msg: tuple) -> bool:
    """Send ``msg``; False (no traceback) if the main process has closed its end or died."""
    try:
        conn.send(msg)
        return True
    except (OSError, EOFError):  # BrokenPipeError, ConnectionResetError
        return False


def _exit_with_parent() -> None:
    """Exit at once, silently, when the main process is gone (``kill -9``, a crash), even in
    the middle of a slice: nobody would read its result."""
    import multiprocessing

    parent = multiprocessing.parent_process()
    if parent is None:
        return

    def watch() -> None:
        parent.join()  # returns when the parent's end of the start pipe closes: it exited
        os._exit(0)

    threading.Thread(target=watch, name="morphdev-parent-watch", daemon=True).start()
