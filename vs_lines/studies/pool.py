"""The sweep's local worker processes: they die with the sweep, and an interrupted sweep keeps what they
finished.

- Each worker asks the kernel (Linux ``prctl(PR_SET_PDEATHSIG)``) to kill it when the sweep's process dies,
  even by SIGKILL, so no worker is left running on its own.
- A worker ignores SIGINT between chunks; within one, the first SIGINT (Ctrl-C in the terminal, or the sweep
  passing on its own SIGINT or SIGTERM) ends the chunk, which returns the runs it finished: the loop ends the
  runs in flight as ``interrupted`` and those are left out, to be run again when the sweep resumes.
"""

from __future__ import annotations

import ctypes
import os
import signal
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor, as_completed, wait
from types import FrameType
from typing import Any

Record = dict[str, Any]
PR_SET_PDEATHSIG = 1  #: linux/prctl.h
GRACE_S = 60.0  #: [s] how long an interrupted sweep waits for its workers to return their finished runs


def die_with(parent: int) -> None:
    """Worker initializer: killed when ``parent`` dies; SIGINT ignored until a chunk starts."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: the workers end when their queue closes
        return
    if os.getppid() != parent:  # the parent died before the request was made
        os._exit(1)


def finished_runs(function: Callable[..., list[Record]], *args: Any) -> list[Record]:
    """``function(*args)`` (a chunk's records) in a worker, interruptible by one SIGINT: then the records of
    the runs it finished (none if it was interrupted before returning), never one marked ``interrupted``."""
    signal.signal(signal.SIGINT, _interrupt_once)
    try:
        records = function(*args)
    except KeyboardInterrupt:
        records = []
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    return [r for r in records if r.get("status") != "interrupted"]


def _interrupt_once(signum: int, frame: FrameType | None) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second SIGINT must not cut the chunk's own ending short
    raise KeyboardInterrupt


def completed(function: Callable[..., list[Record]], jobs: list[tuple[Any, ...]], workers: int | None
              ) -> Iterator[list[Record]]:
    """The records of ``function(*job)`` for each job, as each finishes, from worker processes. On
    KeyboardInterrupt (or SIGTERM's :class:`vs_lines.interrupt.Terminated`): no new job starts, the running
    ones are interrupted and what they finished is yielded, then the interrupt goes on."""
    pool = ProcessPoolExecutor(max_workers=workers or os.cpu_count(), initializer=die_with,
                               initargs=(os.getpid(),))
    futures = [pool.submit(finished_runs, function, *job) for job in jobs]
    pending = set(futures)
    try:
        for future in as_completed(futures):
            pending.discard(future)
            yield future.result()
    except KeyboardInterrupt:
        pool.shutdown(wait=False, cancel_futures=True)
        _signal_workers(pool, signal.SIGINT)
        finished = wait(pending, timeout=GRACE_S).done
        _signal_workers(pool, signal.SIGKILL)
        yield from _results(finished)
        raise
    except BaseException:  # the caller stopped (a failed write) or a chunk failed: no worker outlives it
        _signal_workers(pool, signal.SIGKILL)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _results(futures: set[Future[list[Record]]]) -> Iterator[list[Record]]:
    for future in futures:
        if not future.cancelled() and future.exception() is None:
            yield future.result()


def _signal_workers(pool: ProcessPoolExecutor, signum: int) -> None:
    """Send ``signum`` to every live worker of ``pool``."""
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        if process.is_alive() and process.pid is not None:
            try:
                os.kill(process.pid, signum)
            except ProcessLookupError:
                pass
