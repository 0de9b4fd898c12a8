"""A run's background writer: one thread that writes a generation's files while the next
generation simulates.

Writing a file safely (temp file, ``fsync``, rename) mostly waits for the disk. The generation
loop hands the writer a finished generation as one *batch*: a function that writes the files
from data built beforehand on the main thread (text already encoded, rows copied), so nothing
the loop changes afterwards can reach the files. Batches run one at a time, in the order
given (a one-thread :class:`~concurrent.futures.ThreadPoolExecutor`), and at most one is in
flight: :meth:`Writer.submit` first waits for the one before, so the loop never runs more
than a generation ahead of the disk and memory stays flat.

A batch that raises (``WriteFailed``: disk full) is kept and raised again on the main thread
by the next :meth:`~Writer.wait` or :meth:`~Writer.submit`; nothing is written after it.
:attr:`Writer.saved` is the last generation whose batch completed, which the loop's
``run.last_saved`` reads: the batch's last write is the checkpoint, the commit point.
"""
from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from concurrent.futures import wait as wait_for
from typing import Callable


class Writer:
    """One ordered writer thread; started by the first :meth:`submit`, ended by :meth:`close`.

    ``saved`` starts at the generation already on disk (-1: none; a resumed run's last).
    """

    def __init__(self, saved: int = -1, name: str = "morphdev-writer"):
        self.saved = saved
        self._name = name
        self._pool: ThreadPoolExecutor | None = None
        self._future: Future | None = None
        self._error: BaseException | None = None
        self._closed = False

    def submit(self, generation: int, batch: Callable[[], None]) -> None:
        """Run ``batch()`` in the writer thread once the batch before it has completed; its
        completion makes ``generation`` :attr:`saved`. Raises the error of an earlier batch."""
        self.wait()
        if self._closed:
            raise RuntimeError("the run's writer is closed")
        if self._pool is None:
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix=self._name)
        self._future = self._pool.submit(self._run, generation, batch)

    def _run(self, generation: int, batch: Callable[[], None]) -> None:
        batch()
        self.saved = generation  # in the writer thread: the moment the checkpoint is on disk

    def wait(self) -> None:
        """Block until the batch in flight (if any) has completed; raise its error if it failed."""
        if self._future is not None:
            wait_for([self._future])
            error = self._future.exception()
            self._future = None
            if error is not None:
                self._error = error
        if self._error is not None:
            raise self._error

    def close(self) -> BaseException | None:
        """Let the batch in flight complete, end the thread; return a batch's error (not raised).

        Always called when a run ends, however it ends: files stay those of whole generations,
        and nothing is written into the run directory after the run has let go of it.
        """
        try:
            self.wait()
        except BaseException:  # noqa: BLE001 - returned, not raised: the caller decides
            pass
        self._closed = True
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None
        return self._error
