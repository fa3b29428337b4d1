"""Signals as exceptions, and the exit status they end with: SIGINT (Ctrl-C) raises ``KeyboardInterrupt`` as
Python does, SIGTERM raises :class:`Terminated`, a ``KeyboardInterrupt`` too, so that every ``except
KeyboardInterrupt`` that keeps a run's result (the loop's ``interrupted`` status, a sweep's finished runs)
serves both; the command then exits with 128 + the signal's number (130, 143), as a shell reports it.

An exception raised in a finaliser (a generator closed by the garbage collector, a ``__del__``) is printed and
dropped by Python, so a signal arriving there would be lost and the run would go on. A received signal therefore
stays pending: :func:`raise_pending`, called where work goes on (each servo cycle, each phase, each frame),
raises it again, so a lost one ends the run a cycle later instead of never.

Standard library only.
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator
from types import FrameType

#: The signals turned into exceptions.
HANDLED = (signal.SIGINT, signal.SIGTERM)
_received = [signal.SIGINT]  #: the last signal received (Ctrl-C when a test raises KeyboardInterrupt itself)
_pending: list[signal.Signals | None] = [None]  #: a signal received within signals_as_exceptions, if any


class Terminated(KeyboardInterrupt):
    """SIGTERM arrived (``kill``, a job scheduler, a container stopping)."""


def exit_status(error: BaseException | None = None) -> int:
    """128 + the signal that interrupted: 143 for a :class:`Terminated`, else the last one received (130)."""
    signum = signal.SIGTERM if isinstance(error, Terminated) else _received[0]
    return 128 + int(signum)


def signal_name() -> str:
    """The last signal received, in words: ``Ctrl-C`` or ``SIGTERM``."""
    return "SIGTERM" if _received[0] == signal.SIGTERM else "Ctrl-C"


@contextlib.contextmanager
def signals_as_exceptions() -> Iterator[None]:
    """Within: SIGINT raises KeyboardInterrupt and SIGTERM :class:`Terminated`; the previous handlers come back
    after (in the main thread only: elsewhere signals cannot be handled, and nothing changes)."""
    try:
        previous = {signum: signal.signal(signum, _raise) for signum in HANDLED}
    except ValueError:  # not the main thread
        yield
        return
    _received[0], _pending[0] = signal.SIGINT, None
    try:
        yield
    finally:
        _received[0], _pending[0] = signal.SIGINT, None
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def raise_pending() -> None:
    """Raise the interruption of a signal received earlier (its exception may have been dropped in a
    finaliser); nothing when none was. Once a signal has come, every call raises: the work it interrupts
    ends, and only the code that keeps its results (which calls this no more) runs on."""
    if _pending[0] is not None:
        raise _interruption(_pending[0])


@contextlib.contextmanager
def signals_deferred() -> Iterator[None]:
    """Within: SIGINT and SIGTERM are held until the block ends, then handled as they would have been: a write
    and the note of having written it happen together or not at all (no record lost, none written twice).
    Python's handlers are swapped (a thread mask would not hold: any thread may take a process's signal)."""
    held: list[signal.Signals] = []

    def hold(signum: int, frame: FrameType | None) -> None:
        held.append(signal.Signals(signum))

    try:
        previous = {signum: signal.signal(signum, hold) for signum in HANDLED}
    except ValueError:  # not the main thread: signals cannot be handled here anyway
        yield
        return
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if held:
            handler = previous[held[0]]
            if callable(handler):
                handler(held[0], None)
            elif handler == signal.SIG_DFL and held[0] == signal.SIGINT:
                raise KeyboardInterrupt


def _raise(signum: int, frame: FrameType | None) -> None:
    _received[0] = _pending[0] = signal.Signals(signum)
    raise _interruption(_received[0])


def _interruption(signum: signal.Signals) -> KeyboardInterrupt:
    """The exception a signal raises: :class:`Terminated` for SIGTERM, else KeyboardInterrupt."""
    return Terminated("terminated (SIGTERM)") if signum == signal.SIGTERM else KeyboardInterrupt()
