"""Interruption: SIGINT exits 130 and SIGTERM 143 with the summary written (`status: interrupted`) wherever a
run had begun, building and teaching included, and no traceback; an interrupted sweep keeps every finished
run and resumes without running one twice; its workers die with it, even by SIGKILL."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from faults.harness import KINEMATIC, TIMEOUT_S, fingerprint, full_device
from vs_lines.cli import main

ROOT = Path(__file__).resolve().parents[2]


def start(*args: str, cwd: Path) -> subprocess.Popen[str]:
    """``python -m vs_lines ARGS`` started in ``cwd``, its streams captured."""
    return subprocess.Popen([sys.executable, "-m", "vs_lines", *args], cwd=cwd, text=True, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env={**os.environ, "MUJOCO_GL": "egl"})


def interrupt(process: subprocess.Popen[str], signum: int, after_s: float) -> tuple[int, str]:
    """Send ``signum`` after ``after_s``; the exit status and stderr (no traceback allowed)."""
    time.sleep(after_s)
    process.send_signal(signum)
    try:
        _, stderr = process.communicate(timeout=TIMEOUT_S)
    finally:
        process.kill()  # nothing left running if it hung
    assert "Traceback" not in stderr, stderr
    return process.returncode, stderr


def records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


@pytest.mark.parametrize(("signum", "status", "after_s"), [(signal.SIGINT, 130, 6.0), (signal.SIGTERM, 143, 1.5)])
def test_a_cell_run_interrupted_writes_its_summary(tmp_path, signum, status, after_s):
    """SIGINT (while teaching or servoing) or SIGTERM (while building the cell): exit 130 / 143, the summary
    written with status interrupted, the recording complete (no temporary file left)."""
    slow = (ROOT / "scenes" / "translation.toml").read_text().replace("mu_h = 1.0", "mu_h = 0.01")
    (tmp_path / "slow.toml").write_text(slow)  # servoes for minutes: still servoing when the signal comes
    process = start("run", "--scenario", "slow.toml", "--render", "fast", "--max-steps", "100000", "--summary",
                    "s.json", "--record", "r.rrd", cwd=tmp_path)
    code, stderr = interrupt(process, signum, after_s)
    summary = json.loads((tmp_path / "s.json").read_text())
    assert code == status and summary["status"] == "interrupted" and summary["converged"] is False
    assert ("SIGTERM" if signum == signal.SIGTERM else "Ctrl-C") in summary["message"]
    assert set(fingerprint(tmp_path)) <= {"s.json", "r.rrd", "slow.toml"}


def test_ctrl_c_before_the_first_cycle_still_writes_the_summary(tmp_path, monkeypatch, capsys):
    """Ctrl-C while teaching (before the loop): exit 130, summary `interrupted`, 0 steps, no traceback."""
    from vs_lines.loop import run_kinematic as run

    def teaching_interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(run, "simulate", teaching_interrupted)
    assert main([*KINEMATIC, "--summary", str(tmp_path / "s.json")]) == 130
    summary = json.loads((tmp_path / "s.json").read_text())
    assert (summary["status"], summary["steps"]) == ("interrupted", 0) and "before the first" in summary["message"]
    assert json.loads(capsys.readouterr().out) == summary


def test_ctrl_c_while_a_weld_builds_its_cell_still_writes_the_summary(tmp_path, monkeypatch, capsys):
    """Ctrl-C before a weld's first servo cycle: exit 130, the summary `interrupted` with every seam not welded."""
    from vs_lines.plants import cell_run

    def building_interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cell_run, "open_session", building_interrupted)
    assert main(["weld", "--summary", str(tmp_path / "w.json"), "--record", str(tmp_path / "w.rrd")]) == 130
    summary = json.loads((tmp_path / "w.json").read_text())
    assert (summary["status"], summary["steps"], summary["welded"]) == ("interrupted", 0, False)
    assert summary["seams"] and all(s["status"] == "not_welded" for s in summary["seams"])
    assert "before the first" in summary["message"] and json.loads(capsys.readouterr().out) == summary
    assert set(fingerprint(tmp_path)) == {"w.json"}


def test_an_interrupted_sweep_keeps_its_finished_runs_and_resumes_without_duplicates(tmp_path):
    """SIGTERM mid-sweep: exit 143, every line a finished run (none `interrupted`), no run twice; the same
    command then completes the sweep to exactly one line per run."""
    sweep = ("sweep", "--runs", "400", "--workers", "2", "--results", "r.jsonl")
    code, stderr = interrupt(start(*sweep, cwd=tmp_path), signal.SIGTERM, 6.0)
    kept = records(tmp_path / "r.jsonl")
    assert code == 143 and "the same command resumes" in stderr
    assert len({r["run"] for r in kept}) == len(kept) and all(r["status"] != "interrupted" for r in kept)
    done = subprocess.run([sys.executable, "-m", "vs_lines", *sweep], cwd=tmp_path, capture_output=True, text=True,
                          timeout=TIMEOUT_S)
    runs = sorted(r["run"] for r in records(tmp_path / "r.jsonl"))
    assert done.returncode == 0 and runs == list(range(400)) and json.loads(done.stdout)["runs"] == 400
    assert set(fingerprint(tmp_path)) == {"r.jsonl"}


def test_a_killed_sweep_takes_its_workers_with_it(tmp_path):
    """SIGKILL of a sweep's process: its worker processes die too (no orphan left computing)."""
    process = start("sweep", "--runs", "400", "--workers", "2", "--results", "r.jsonl", cwd=tmp_path)
    deadline = time.monotonic() + 60
    workers: list[str] = []
    while time.monotonic() < deadline and len(workers) < 2:
        time.sleep(0.2)
        workers = Path(f"/proc/{process.pid}/task/{process.pid}/children").read_text().split()
    assert workers, "the sweep started no worker"
    process.kill()
    process.communicate(timeout=TIMEOUT_S)
    time.sleep(2.0)
    assert all(_dead(pid) for pid in workers)


def _dead(pid: str) -> bool:
    """Gone, or a zombie waiting for its new parent to reap it."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return True
    return "State:\tZ" in status


def test_a_cell_run_streaming_to_a_closed_pipe_exits_141_and_keeps_its_summary(tmp_path):
    """`run --stdout | head` in the cell: the reader goes away after the first frames, the run exits 141
    quietly (no traceback) and its summary file is written."""
    process = subprocess.Popen([sys.executable, "-m", "vs_lines", "run", "--scenario", "translation", "--render",
                                "fast", "--max-steps", "60", "--summary", "s.json", "--stdout"], cwd=tmp_path,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, env={**os.environ, "MUJOCO_GL": "egl"})
    assert process.stdout is not None
    try:
        process.stdout.read(1 << 16)  # the recording's first frames, then the reader goes away
        process.stdout.close()
        _, stderr = process.communicate(timeout=TIMEOUT_S)
    finally:
        process.kill()  # nothing left running, whatever happened
    assert process.returncode == 141 and b"Traceback" not in stderr
    assert json.loads((tmp_path / "s.json").read_text())["steps"] == 60


@pytest.mark.parametrize("taken", [0, 10, 1 << 12])
def test_a_reader_that_leaves_at_any_byte_of_the_stream_ends_the_run_141(tmp_path, taken):
    """`run --stdout | head -c N`, the reader gone before, inside or past the stream's header: the run ends,
    exit 141, quietly (rerun's own stdout sink hung here in native code, deaf to Ctrl-C; vs-lines now writes the bytes).
    The whole run's recording (about 0.6 MB) outgrows the pipe's buffer, so the writer meets the closed end."""
    process = subprocess.Popen([sys.executable, "-m", "vs_lines", "run", "--sim", "kinematic", "--stdout"],
                               cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               env={**os.environ, "MUJOCO_GL": "egl"})
    assert process.stdout is not None
    try:
        if taken:
            process.stdout.read(taken)
        process.stdout.close()
        _, stderr = process.communicate(timeout=TIMEOUT_S)
    finally:
        process.kill()
    assert process.returncode == 141 and b"Traceback" not in stderr, stderr


def test_a_recording_streamed_into_a_full_disk_exits_74_naming_stdout(tmp_path):
    """`run --stdout > /dev/full`: exit 74 saying stdout could not be written (ENOSPC), no traceback."""
    full = full_device(tmp_path / "full")
    with full.open("wb") as out:
        done = subprocess.run([sys.executable, "-m", "vs_lines", *KINEMATIC, "--stdout"], cwd=tmp_path, stdout=out,
                              stderr=subprocess.PIPE, text=True, timeout=TIMEOUT_S,
                              env={**os.environ, "MUJOCO_GL": "egl"}, check=False)
    assert done.returncode == 74 and "stdout: the recording could not be written" in done.stderr, done.stderr
    assert "No space left" in done.stderr and "Traceback" not in done.stderr


def test_a_signal_inside_signals_deferred_arrives_after_the_block():
    """A write and the note of having written it happen together: SIGINT sent inside the block raises
    KeyboardInterrupt only once the block has ended (the replay's results flush relies on it)."""
    from vs_lines.interrupt import signals_as_exceptions, signals_deferred

    done = []
    with signals_as_exceptions(), pytest.raises(KeyboardInterrupt):
        with signals_deferred():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            done.append("written")
            done.append("noted")
    assert done == ["written", "noted"]


class _SignalsInFinaliser:
    """An object whose finaliser takes a signal: Python prints and drops the exception the handler raises
    there (as for a generator the garbage collector closes), so only the pending signal is left."""

    def __init__(self, signum: int) -> None:
        self.signum = signum

    def __del__(self) -> None:
        os.kill(os.getpid(), self.signum)
        time.sleep(0.05)  # the handler runs here, inside the finaliser


def _drop_a_signal(signum: int) -> None:
    """Take ``signum`` inside a finaliser (its exception dropped) and go on as if nothing had come."""
    _SignalsInFinaliser(signum)  # finalised at once: no reference is kept


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_a_signal_dropped_in_a_finaliser_is_raised_where_work_goes_on():
    """The exception of a SIGTERM taken in a finaliser is lost; raise_pending raises it again (Terminated,
    exit 143), and nothing is pending once the command's signal handling has ended."""
    from vs_lines.interrupt import Terminated, exit_status, raise_pending, signals_as_exceptions

    with signals_as_exceptions():
        raise_pending()  # nothing came: nothing raised
        _drop_a_signal(signal.SIGTERM)
        with pytest.raises(Terminated) as caught:
            raise_pending()
        assert exit_status(caught.value) == 143
    raise_pending()  # outside: nothing pending


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_a_run_whose_signal_was_dropped_while_building_ends_interrupted(tmp_path, monkeypatch, capsys):
    """SIGTERM taken in a finaliser before the loop (CI saw one in a URDF parser's iterator closed by the
    garbage collector, and the run went on servoing): the loop's first cycle ends it, exit 143, summary
    interrupted and naming SIGTERM, the recording holding the one sample where it started."""
    from vs_lines.loop import run_kinematic as run

    simulate = run.simulate

    def building_drops_a_signal(*args, **kwargs):
        _drop_a_signal(signal.SIGTERM)
        return simulate(*args, **kwargs)

    monkeypatch.setattr(run, "simulate", building_drops_a_signal)
    assert main([*KINEMATIC, "--summary", str(tmp_path / "s.json"), "--record", str(tmp_path / "r.rrd")]) == 143
    summary = json.loads((tmp_path / "s.json").read_text())
    assert (summary["status"], summary["steps"]) == ("interrupted", 0) and "SIGTERM" in summary["message"]
    from vs_lines.record.reader import read_recording

    assert len(read_recording(tmp_path / "r.rrd").poses) == 1
