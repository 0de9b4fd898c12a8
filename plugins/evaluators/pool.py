"""``evaluator=pool``: persistent worker processes, each owning one simulator.

Why not ``multiprocessing.Pool`` or ``ProcessPoolExecutor``: a killed worker hangs the
first and breaks the whole second, and neither lets a worker keep one slice and its engine
state. Here each worker is a ``spawn``/``forkserver`` process (never ``fork``: engines keep
threads and GL/solver state that a fork copies half-way) with its own pipe. Workers start
once, on the first generation, and rebuild their simulator from the
:class:`~morphdev.evaluator.SimulatorSpec` (a name and plain dicts) through the registry;
they keep the compiled-model cache across generations. Per generation, the population's
targets are cut into contiguous chunks that shrink towards the end
(:func:`~.slices.dispatch_chunks`: large first, single episodes last) and each chunk goes,
with the body (a frozen dataclass of tuples and floats), to whichever worker is free; only
numbers come back, into the chunk's place, so the result is in population order whichever
worker ran what. Episodes differ in cost (their contacts): equal halves would leave one
worker idle while the other finishes, and handing out one chunk per reply keeps the round
trips to a few per worker.

Faults: every wait is bounded (``timeout``, ``start_timeout``). A worker that dies or
times out is reaped, restarted and given its chunk again, ``retries`` times; then the pool
shuts down and :class:`~.slices.WorkerFailed` names the worker, its pid, the engine and the
chunk's episodes. ``close()`` stops and joins every worker, so no zombie is left.

Stopping: a worker starts with SIGINT blocked and then ignores it, so a Ctrl-C (which the
terminal sends to every process of the group) reaches only the main process, which stops
the workers itself; a worker whose main process is gone exits at once and silently.
Only as many workers start as the population has episodes (never an idle process).
"""
from __future__ import annotations

import contextlib
import dataclasses
import os
import pickle
import signal
import sys
import threading
import time
import weakref
from collections import deque
from dataclasses import dataclass
from multiprocessing import get_context, resource_tracker
from multiprocessing.connection import Connection, wait
from typing import Any

import numpy as np

from morphdev.body import Body
from morphdev.evaluator import Evaluator, SimulatorSpec
from morphdev.exits import Stopped
from morphdev.simulator import BatchResult, GrowthPlan

from .config import PoolConfig, resolve_workers
from .slices import WorkerFailed, arrays_to_result, dispatch_chunks
from .worker import serve


@dataclass
class _Worker:
    index: int
    process: Any  # a multiprocessing Process of the chosen context
    conn: Connection
    pid: int


class _Died(Exception):
    """A worker process ended (or hung) where it should have answered; retry it."""


def _exit_text(process) -> str:
    process.join(timeout=2.0)
    code = process.exitcode
    if code is None:
        return "did not exit"
    if code < 0:
        try:
            return f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with code {code}"


def _stop_signal(signum: int) -> KeyboardInterrupt:
    """The stop a signal means here: KeyboardInterrupt for Ctrl-C, :class:`Stopped` for SIGTERM."""
    return KeyboardInterrupt() if signum == signal.SIGINT else Stopped(signum)


@contextlib.contextmanager
def _signals_deferred():
    """Hold back Ctrl-C and SIGTERM while a worker process is started.

    ``Process.start()`` cut short between exec and sending the child its start data leaves a
    child that dies with an EOFError traceback. So here a signal's Python handler only
    notes it, and runs once the start is done. SIGINT is also blocked in this thread: the
    child inherits the blocked mask through exec, so a Ctrl-C to the process group cannot
    raise KeyboardInterrupt in it while it imports (the worker ignores SIGINT, then unblocks it).
    """
    main = threading.current_thread() is threading.main_thread()
    noted: list[int] = []
    handlers = {}
    if main:
        for sig in (signal.SIGINT, signal.SIGTERM):
            handlers[sig] = signal.signal(sig, lambda signum, frame: noted.append(signum))
    blocked = hasattr(signal, "pthread_sigmask")
    old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}) if blocked else None
    try:
        yield
    finally:
        if blocked:
            signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
        for sig in dict.fromkeys(noted):
            handler = handlers[sig]
            if callable(handler):
                handler(sig, None)  # e.g. raises KeyboardInterrupt, now that the child is started
            elif handler == signal.SIG_DFL:
                os.kill(os.getpid(), sig)


def _stop(workers: list[_Worker | None], grace: float = 5.0) -> None:
    """Stop, then terminate, then kill and always join (reap) every worker."""
    for w in workers:
        if w is not None:
            try:
                w.conn.send(("stop",))
            except (OSError, ValueError):
                pass
    deadline = time.monotonic() + grace
    for w in workers:
        if w is None:
            continue
        w.process.join(timeout=max(0.0, deadline - time.monotonic()))
        for action in (w.process.terminate, w.process.kill):
            if w.process.exitcode is not None:
                break
            action()
            w.process.join(timeout=2.0)
        w.conn.close()
    workers[:] = [None] * len(workers)


class PoolEvaluator(Evaluator):
    """A process pool for every engine; see the module docstring."""

    def __init__(self, config: PoolConfig, spec: SimulatorSpec):
        super().__init__(config, spec)
        self._growth: GrowthPlan | None = None  # the generation's growth plan, sliced per chunk
        self.workers = resolve_workers(config.workers)
        self._ctx = get_context(config.start_method)
        self._spec = dataclasses.asdict(spec)
        self._pool: list[_Worker | None] = [None] * self.workers
        # Workers never outlive the evaluator, even if close() is forgotten.
        self._finalizer = weakref.finalize(self, _stop, self._pool)

    # -- workers ---------------------------------------------------------------------
    def worker_pids(self) -> list[int | None]:
        """The pid of each worker (None: not started); for diagnostics and fault tests."""
        return [w.pid if w is not None else None for w in self._pool]

    def _label(self, i: int, pid: int | None = None) -> str:
        pid = pid if pid is not None else (self._pool[i].pid if self._pool[i] else None)
        return f"evaluator=pool: worker {i} (pid {pid}, sim={self.spec.name})"

    def _launch(self, i: int) -> tuple[Any, Connection]:
        main_end, worker_end = self._ctx.Pipe(duplex=True)
        process = self._ctx.Process(
            target=serve, args=(worker_end, self._spec), name=f"morphdev-pool-{i}", daemon=True
        )
        # multiprocessing starts its resource tracker on the first spawn and then *unblocks*
        # SIGINT in the calling thread (resource_tracker.ensure_running), so a worker spawned
        # right after it would start with Ctrl-C deliverable while it imports; start the
        # tracker first, outside the block.
        if self.config.start_method != "fork":
            resource_tracker.ensure_running()
        with _signals_deferred():
            process.start()
        worker_end.close()  # the worker holds the only other end: its death gives EOF here
        return process, main_end

    def _start(self, indices: list[int]) -> None:
        """Start workers ``indices`` together and wait (bounded) until each has its simulator."""
        started: dict = {}
        try:
            for i in indices:
                started[i] = self._launch(i)
            self._await_ready(started)
        except KeyboardInterrupt:
            self._drop(started)  # the workers not handed to the pool yet
            raise

    def _await_ready(self, started: dict) -> None:
        deadline = time.monotonic() + self.config.start_timeout
        waiting = dict(started)
        while waiting:
            left = deadline - time.monotonic()
            if left <= 0:
                for process, conn in waiting.values():
                    process.kill()
                i = next(iter(waiting))
                self._drop(started)
                raise _Died(f"did not start within {self.config.start_timeout:g} s", i)
            objects = {}
            for i, (process, conn) in waiting.items():
                objects[conn] = i
                objects[process.sentinel] = i
            for obj in wait(list(objects), timeout=left):
                i = objects[obj]
                if i not in waiting:
                    continue
                process, conn = waiting[i]
                try:
                    msg = conn.recv()
                except (EOFError, OSError):
                    text = _exit_text(process)
                    self._drop(started)
                    if process.exitcode in (-signal.SIGINT, -signal.SIGTERM):
                        # A worker still starting has no handler yet; a Ctrl-C or SIGTERM to the
                        # process group killed it, and the same signal stops this run too.
                        raise _stop_signal(-process.exitcode) from None
                    raise _Died(f"{text} while starting", i) from None
                if msg[0] == "error":  # building the simulator raised: retrying cannot help
                    self._drop(started)
                    self._shutdown()
                    raise WorkerFailed(f"{self._label(i, process.pid)} could not build its simulator:\n{msg[1]}")
                self._pool[i] = _Worker(i, process, conn, msg[1])
                del waiting[i]

    def _drop(self, started: dict) -> None:
        for i, (process, conn) in started.items():
            if self._pool[i] is None or self._pool[i].process is not process:
                process.kill()
                process.join(timeout=2.0)
                conn.close()

    def _ensure_started(self, needed: int) -> None:
        missing = [i for i, w in enumerate(self._pool[:needed]) if w is None]
        if missing:
            try:
                self._start(missing)
            except _Died as err:
                self._shutdown()
                reason, i = err.args
                raise WorkerFailed(f"{self._label(i)} {reason}") from None

    def _kill(self, i: int) -> None:
        w = self._pool[i]
        if w is not None:
            w.process.kill()
            w.process.join(timeout=2.0)
            w.conn.close()
            self._pool[i] = None

    def _shutdown(self) -> None:
        _stop(self._pool)

    # -- one generation ---------------------------------------------------------------
    def simulate(self, body: Body, targets: np.ndarray, growth: GrowthPlan | None = None) -> BatchResult:
        """Chunks of ``targets`` (and of ``growth``, each chunk's episodes' growth plans) to
        whichever worker is free; retry a dead worker's chunk."""
        targets = np.ascontiguousarray(targets, dtype=np.float64)
        self._growth = growth
        chunks = dispatch_chunks(len(targets), self.workers)
        started = min(self.workers, len(chunks))
        self._ensure_started(started)
        results: list = [None] * len(chunks)
        failures = [0] * len(chunks)
        todo = deque(range(len(chunks)))  # chunks not handed out yet, in population order
        running: dict[int, int] = {}  # worker -> the chunk it is running
        deadline: dict[int, float] = {}
        try:
            for i in range(started):
                self._hand_out(i, todo.popleft(), running, chunks, body, targets, deadline)
            while running:
                objects = {}
                for i in running:
                    objects[self._pool[i].conn] = i
                    objects[self._pool[i].process.sentinel] = i
                left = min(deadline[i] for i in running) - time.monotonic()
                handled = set()
                for obj in wait(list(objects), timeout=max(0.0, left)):
                    i = objects[obj]
                    if i in handled:
                        continue
                    handled.add(i)
                    try:
                        results[running[i]] = self._receive(i)
                    except _Died as err:
                        self._retry(i, str(err), failures, running, chunks, body, targets, deadline)
                        continue
                    del running[i]
                    if todo:
                        self._hand_out(i, todo.popleft(), running, chunks, body, targets, deadline)
                now = time.monotonic()
                for i in sorted(set(running) - handled):
                    if now > deadline[i]:
                        self._kill(i)
                        why = f"took longer than timeout={self.config.timeout:g} s"
                        self._retry(i, why, failures, running, chunks, body, targets, deadline)
        except BaseException:
            # Replies still on their way would be read as the next generation's: start over.
            # The chunks' work is lost anyway, so the workers get little time to finish it.
            _stop(self._pool, grace=1.0)
            raise
        return arrays_to_result(results)

    def _hand_out(self, i, c, running, chunks, body, targets, deadline) -> None:
        """Send chunk ``c`` to worker ``i`` and start its clock."""
        a, b = chunks[c]
        running[i] = c
        growth = None if self._growth is None else self._growth.part(a, b).arrays()
        self._send(i, body, targets[a:b], growth)
        deadline[i] = time.monotonic() + self.config.timeout

    def _send(self, i: int, body: Body, part: np.ndarray, growth: tuple | None = None) -> None:
        try:
            self._pool[i].conn.send(("run", body, part) if growth is None else ("run", body, part, growth))
        except (OSError, ValueError):
            pass  # a dead worker: its sentinel or EOF reports it in the wait loop

    def _receive(self, i: int):
        w = self._pool[i]
        try:
            msg = w.conn.recv()
        except (EOFError, OSError, pickle.UnpicklingError):
            raise _Died(_exit_text(w.process)) from None
        if msg[0] == "ok":
            return msg[1]
        raise RuntimeError(f"{self._label(i)} raised while simulating:\n{msg[1]}")

    def _retry(self, i, why, failures, running, chunks, body, targets, deadline) -> None:
        """Restart worker ``i`` and resend the chunk it was running, or raise WorkerFailed."""
        c = running[i]
        a, b = chunks[c]
        pid = self._pool[i].pid if self._pool[i] is not None else None
        while True:
            failures[c] += 1
            if failures[c] > self.config.retries:
                raise WorkerFailed(
                    f"{self._label(i, pid)} {why} while running episodes {a}..{b - 1}; it was "
                    f"restarted {self.config.retries} time(s) for this slice; giving up")
            # Said on stderr: a user should know a worker died, even when the retry saves the run.
            print(f"morphdev: {self._label(i, pid)} {why}; restarting it for episodes {a}..{b - 1}",
                  file=sys.stderr, flush=True)
            self._kill(i)
            try:
                self._start([i])
            except _Died as err:
                why = err.args[0]
                continue
            pid = self._pool[i].pid
            self._hand_out(i, c, running, chunks, body, targets, deadline)
            return

    def close(self) -> None:
        """Stop and join every worker (and the closed-loop simulator, if one was built)."""
        self._shutdown()
        super().close()
