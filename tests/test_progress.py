"""Progress on stderr: phases, counts, elapsed time, rate, an ETA only where the total is real; silent off a
terminal."""

from __future__ import annotations

import io

from vs_lines.io.progress import BUILDING, SERVOING, SWEEPING, TEACHING, ProgressBar, format_duration


class FakeTerminal(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


class Clock:
    """A clock the test moves by hand [s]."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def final_lines(text: str) -> list[str]:
    """What a terminal shows: each line's last redraw."""
    return [line.split("\r\x1b[K")[-1] for line in text.split("\n") if line]


def test_a_capped_phase_shows_count_rate_and_no_eta():
    """Servoing against a step budget: cycles done, the cap, elapsed time and cycles/s, never an ETA or a bar."""
    stream, clock = FakeTerminal(), Clock()
    bar = ProgressBar("complex (mujoco)", stream, clock=clock)
    bar.phase(SERVOING)
    clock.now = 4.0
    bar(200, 1500)
    assert bar.line() == "complex (mujoco): servoing 200 cycles (cap 1500) · 4.0 s · 50 cycles/s"
    bar.close()
    assert "ETA" not in stream.getvalue() and "#" not in stream.getvalue()


def test_a_known_total_shows_a_bar_and_a_true_eta():
    """A sweep of 100 runs, 25 done in 10 s: 2.5 runs/s and 30 s left."""
    clock = Clock()
    bar = ProgressBar("sweep", FakeTerminal(), width=4, clock=clock)
    bar.phase(SWEEPING)
    clock.now = 10.0
    bar(25, 100)
    assert bar.line() == "sweep: sweeping [#...] 25/100 runs · 10.0 s · 2.5 runs/s · ETA 30.0 s"
    bar(100, 100)
    assert "ETA" not in bar.line()


def test_an_unknown_total_shows_the_count_and_rate_only():
    """A replayed stream whose frame count is not known (total None): cycles done and cycles/s, no bar, no
    ETA, and no error (comparing a count with None raised TypeError)."""
    clock = Clock()
    bar = ProgressBar("track", FakeTerminal(), width=4, clock=clock)
    bar.phase(SERVOING)
    clock.now = 2.0
    bar(50, None)
    assert bar.line() == "track: servoing 50 cycles · 2.0 s · 25 cycles/s"


def test_each_phase_keeps_a_line_with_its_own_duration():
    """Building, teaching and servoing each end on their own line, timed from their own start."""
    stream, clock = FakeTerminal(), Clock()
    bar = ProgressBar("run", stream, width=2, clock=clock)
    bar.phase(BUILDING)
    clock.now = 1.5
    bar.phase(TEACHING)
    clock.now = 2.5
    bar(31, 31)
    bar.phase(SERVOING)
    clock.now = 4.5
    bar(100, 1500)
    bar.close()
    assert final_lines(stream.getvalue()) == [
        "run: building the cell · 1.5 s",
        "run: teaching [##] 31/31 frames · 1.0 s · 31 frames/s",
        "run: servoing 100 cycles (cap 1500) · 2.0 s · 50 cycles/s",
    ]


def test_redraws_are_throttled_but_the_last_count_is_drawn():
    """Calls within 0.1 s of a redraw draw nothing, except the one that completes the total."""
    stream, clock = FakeTerminal(), Clock()
    bar = ProgressBar("sweep", stream, clock=clock)
    bar.phase(SWEEPING)
    drawn = stream.getvalue().count("\r")
    clock.now = 0.05
    bar(1, 3)
    assert stream.getvalue().count("\r") == drawn
    bar(3, 3)
    assert stream.getvalue().count("\r") == drawn + 1


def test_silent_when_not_a_terminal():
    """Off a terminal (a log file, a pipe) nothing is written, whatever the calls."""
    stream = io.StringIO()
    bar = ProgressBar("run", stream)
    bar.phase(BUILDING)
    bar.phase(SERVOING)
    bar(10, 100)
    bar.close()
    assert stream.getvalue() == ""


def test_durations_read_naturally():
    """Seconds with a decimal, then minutes and seconds, then hours and minutes."""
    assert [format_duration(s) for s in (4.84, 125, 3720)] == ["4.8 s", "2 min 05 s", "1 h 02 min"]
