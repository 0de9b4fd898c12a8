"""How a morphdev command ends: its exit codes, a one-line failure, and stopping on a signal.

Exit codes of ``python -m morphdev`` (docs/concepts.md, "Reliability"):

====  =====================================================================================
0     the run finished (or had finished already)
2     bad input: a config value, or a run file that is corrupt or of another config/format
74    a write failed (disk full, quota, I/O error); the last finished generation is saved
75    the run directory is in use by another morphdev process (its pid is named)
130   stopped by Ctrl-C (SIGINT) after the last finished generation
143   stopped by SIGTERM (a cluster's time limit, ``kill``) after the last finished generation
====  =====================================================================================
"""
from __future__ import annotations

import os
import signal
import sys

EXIT_BAD_INPUT = 2
EXIT_WRITE_FAILED = 74  # sysexits.h EX_IOERR
EXIT_BUSY = 75  # sysexits.h EX_TEMPFAIL: try again once the other process has ended
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def fail(message: str, code: int = EXIT_BAD_INPUT) -> None:
    """Print one line and exit with ``code`` (traceback with HYDRA_FULL_ERROR=1)."""
    if os.environ.get("HYDRA_FULL_ERROR") == "1" and sys.exc_info()[0] is not None:
        raise
    print(f"morphdev: error: {message}", file=sys.stderr)
    raise SystemExit(code)


class Stopped(KeyboardInterrupt):
    """Raised by the SIGTERM handler: stop like Ctrl-C, but exit with 128 + the signal's number."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def stop_on_signals() -> None:
    """SIGTERM (a cluster's time limit or preemption, ``kill``) stops the run like Ctrl-C."""
    def handler(signum, frame):
        raise Stopped(signum)

    signal.signal(signal.SIGTERM, handler)


def stop_reason(stop: KeyboardInterrupt) -> str:
    """``interrupted`` for Ctrl-C, ``stopped by SIGTERM`` for a :class:`Stopped`."""
    return f"stopped by {signal.Signals(stop.signum).name}" if isinstance(stop, Stopped) else "interrupted"


def exit_code(stop: KeyboardInterrupt) -> int:
    """The shell's convention, 128 + the signal's number: 130 for Ctrl-C, 143 for SIGTERM."""
    return 128 + (stop.signum if isinstance(stop, Stopped) else signal.SIGINT)


def ignore_stops() -> dict:
    """Ignore Ctrl-C and SIGTERM from now on; return the handlers they had, for
    :func:`restore_handlers`. Outside the main thread (signals are not ours to set) nothing
    changes and the result is empty."""
    previous = {}
    try:
        for sig in STOP_SIGNALS:
            previous[sig] = signal.signal(sig, signal.SIG_IGN)
    except ValueError:
        pass
    return previous


def restore_handlers(previous: dict) -> None:
    """Give each signal back the handler :func:`ignore_stops` returned for it."""
    for sig, handler in previous.items():
        signal.signal(sig, signal.SIG_DFL if handler is None else handler)
