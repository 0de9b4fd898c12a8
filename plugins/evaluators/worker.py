"""The loop a pool worker process runs: rebuild the simulator from plain data, run slices.

Kept apart from :mod:`.pool` and light to import, because every spawned worker imports it.
The protocol over the worker's pipe (each message a tuple of plain data and numpy arrays):

    worker -> main   ("ready", pid)                     once the simulator is built
    main -> worker   ("run", body, targets[S, K, A])    one slice of a generation
    worker -> main   ("ok", (front_start, front_end, unstable))
    worker -> main   ("error", traceback text)          the simulator raised
    main -> worker   ("stop",)                          or EOF: leave the loop, exit

``body`` is the frozen :class:`~morphdev.body.Body` dataclass (tuples and floats, no plugin
object); the simulator keeps its compiled-model cache across generations.
"""
from __future__ import annotations

import os
import signal
import traceback
from multiprocessing.connection import Connection


def serve(conn: Connection, spec: dict) -> None:
    """Entry point of a worker process: ``spec`` is a SimulatorSpec as a dict."""
    # Ctrl-C reaches the whole process group; the main process stops the workers itself
    # (Evaluator.close), so a worker must not die half-way through a reply.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    from morphdev.evaluator import SimulatorSpec

    from .slices import result_to_arrays

    try:
        sim = SimulatorSpec(**spec).build()
    except Exception:
        conn.send(("error", traceback.format_exc()))
        return
    conn.send(("ready", os.getpid()))
    try:
        while True:
            try:
                msg = conn.recv()
            except (EOFError, OSError):  # the main process is gone: exit, never linger
                break
            if msg[0] != "run":
                break
            _, body, targets = msg
            try:
                reply = ("ok", result_to_arrays(sim.simulate_batch(body, targets, threads=1)))
            except Exception:
                reply = ("error", traceback.format_exc())
            conn.send(reply)
    finally:
        sim.close()
        conn.close()
