"""A run's background writer: one thread that writes a generation's files while the next
generation simulates.

Writing a file safely (temp file, ``fsync``, rename) mostly waits for the disk. The generation
loop hands the writer a finished generation as one *batch*: a function that writes the files
from data built beforehand on the main thread (text already encoded, rows copied), so nothing
the loop changes afterwards can reach the files. Batches run one at a time, in the order
given, and at most one is in flight: :meth:`Writer.submit` first waits for the one before,
so the loop never runs more than a generation ahead of the disk and memory stays flat.

A batch that raises (``WriteFailed``: disk full) is kept and raised again on the main thread
by the next :meth:`~Writer.wait` or :meth:`~Writer.submit`; nothing is written after it.
:attr:`Writer.saved` is the last generation whose batch completed, which the loop's
``run.last_saved`` reads: the batch's last write is the checkpoint, the commit point.
"""
from __future__ import annotations

import threading
from typing import Callable


class Writer:
    """One ordered writer thread; started by the first :meth:`submit`, ended by :meth:`close`.

    ``saved`` starts at the generation already on disk (-1: none; a resumed run's last).
    """

    def __init__(self, saved: int = -1, name: str = "morphdev-writer"):
        self.saved = saved
        self._name = name
        self._cond = threading.Condition()
        self._batch: tuple[int, Callable[[], None]] | None = None
        self._error: BaseException | None = None
        self._closing = False
        self._thread: threading.Thread | None = None

    def submit(self, generation: int, batch: Callable[[], None]) -> None:
        """Run ``batch()`` in the writer thread once the batch before it has completed; its
        completion makes ``generation`` :attr:`saved`. Raises the error of an earlier batch."""
        self.wait()
        with self._cond:
            if self._closing:
                raise RuntimeError("the run's writer is closed")
            self._batch = (generation, batch)
            if self._thread is None:
                # A daemon: a process that ends without closing the writer (an error in a
                # caller's code) is not kept alive by it; a run always closes it.
                self._thread = threading.Thread(target=self._work, name=self._name, daemon=True)
                self._thread.start()
            self._cond.notify_all()

    def wait(self) -> None:
        """Block until the batch in flight (if any) has completed; raise its error if it failed."""
        with self._cond:
            while self._batch is not None and self._error is None:
                self._cond.wait()
            if self._error is not None:
                raise self._error

    @property
    def error(self) -> BaseException | None:
        """The error of a failed batch (None: every batch so far completed)."""
        return self._error

    def close(self) -> BaseException | None:
        """Let the batch in flight complete, end the thread; return a batch's error (not raised).

        Always called when a run ends, however it ends: files stay those of whole generations,
        and nothing is written into the run directory after the run has let go of it.
        """
        with self._cond:
            self._closing = True
            self._cond.notify_all()
            thread = self._thread
        if thread is not None:
            thread.join()
        return self._error

    def _work(self) -> None:
        while True:
            with self._cond:
                while self._batch is None and not self._closing:
                    self._cond.wait()
                if self._batch is None:
                    return
                generation, batch = self._batch
            try:
                batch()
            except BaseException as err:  # noqa: BLE001 - raised again on the main thread
                with self._cond:
                    self._error = err
                    self._batch = None
                    self._closing = True  # nothing is written after a failed batch
                    self._cond.notify_all()
                return
            with self._cond:
                self.saved = generation
                self._batch = None
                self._cond.notify_all()
