"""Dependency-free progress on stderr, drawn only when it is a terminal: the phase of a run, what it has done,
the elapsed time and the rate, and an estimate of the time left only where the total is known.

A step budget is only a cap (a run stops when it converges), so a servo phase shows the cycles done and the
rate, never a bar to the cap nor an ETA; a sweep knows its number of runs, so it shows a bar and an ETA.
Each phase keeps its own line, ending with its final count and duration::

    complex (mujoco): building the cell · 1.4 s
    complex (mujoco): teaching [########################] 31/31 frames · 4.8 s · 6.5 frames/s
    complex (mujoco): servoing 530 cycles (cap 1500) · 10.3 s · 51.5 cycles/s
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import NamedTuple, TextIO

REDRAW_S = 0.1  #: [s] at most one redraw per interval (the last count is always drawn)
CLEAR_LINE = "\r\x1b[K"  #: back to the line's start, erase it


class Phase(NamedTuple):
    """A named part of a run: the unit of what it counts, and whether its total is only a cap."""

    name: str
    unit: str = ""
    capped: bool = False  #: the total is an upper bound (a step budget): no bar, no ETA


BUILDING = Phase("building the cell")
TEACHING = Phase("teaching", "frames")
SERVOING = Phase("servoing", "cycles", capped=True)
SWEEPING = Phase("sweeping", "runs")


class ProgressBar:
    """Call with (done, total) as work proceeds; :meth:`phase` starts a new phase on a new line; :meth:`close`
    ends the last line. Silent (draws nothing) when ``stream`` is not a terminal."""

    def __init__(self, label: str, stream: TextIO | None = None, width: int = 24,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.label, self.width, self.clock = label, width, clock
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty()
        self._phase = SERVOING
        self._start = self._last = clock()
        self._counts: tuple[int, int | None] | None = None  # total None: not known (a stream)
        self._drawn = False

    @property
    def current(self) -> Phase:
        """The phase under way."""
        return self._phase

    def phase(self, phase: Phase) -> None:
        """End the current phase's line (if drawn) and start ``phase``, its clock from zero."""
        self._finish_line()
        self._phase, self._counts = phase, None
        self._start = self.clock()
        self._draw()

    def __call__(self, done: int, total: int | None) -> None:
        now = self.clock()
        self._counts = (done, total)
        if now - self._last >= REDRAW_S or (total is not None and done >= total):
            self._draw()

    def close(self) -> None:
        """Finish the last line (if one was drawn)."""
        self._finish_line()

    def line(self) -> str:
        """The current phase's status line, without control characters."""
        elapsed = self.clock() - self._start
        parts = [f"{self.label}: {self._phase.name}{self._count_text()}", format_duration(elapsed)]
        if self._counts is not None and self._counts[0] > 0 and elapsed > 0:
            done, total = self._counts
            rate = done / elapsed
            parts.append(f"{rate:.3g} {self._phase.unit}/s")
            if not self._phase.capped and total is not None and done < total:
                parts.append(f"ETA {format_duration((total - done) / rate)}")
        return " · ".join(parts)

    def _count_text(self) -> str:
        if self._counts is None:
            return ""
        done, total = self._counts
        unit = self._phase.unit
        if total is None:
            return f" {done} {unit}"
        if self._phase.capped:
            return f" {done} {unit} (cap {total})"
        filled = min(self.width, int(self.width * done / max(total, 1)))
        return f" [{'#' * filled}{'.' * (self.width - filled)}] {done}/{total} {unit}"

    def _draw(self) -> None:
        if not self.enabled:
            return
        self._last = self.clock()
        self.stream.write(CLEAR_LINE + self.line())
        self.stream.flush()
        self._drawn = True

    def _finish_line(self) -> None:
        if self._drawn:
            self._draw()  # the phase's final count and duration
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False


def format_duration(seconds: float) -> str:
    """``4.8 s``, ``2 min 05 s``, ``1 h 02 min``."""
    if seconds < 60:
        return f"{seconds:.1f} s"
    minutes, secs = divmod(int(round(seconds)), 60)
    if minutes < 60:
        return f"{minutes} min {secs:02d} s"
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min"
