"""Live viewing of a run with rerun's standard options: the option names are rerun's, each destination gets
the whole recording (a saved file, a connected viewer, stdout, a gRPC server), and the cell run reports its
phases and the files it wrote."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest
import rerun as rr
import rerun.chunk

from vs_lines.cli import _parser, main
from vs_lines.config.scenario import load_scenario
from vs_lines.errors import VsLinesError
from vs_lines.io.progress import BUILDING, SERVOING, TEACHING
from vs_lines.loop.run import run_in_cell, run_scenario
from vs_lines.plants.cell_run import TEACH_FRAMES
from vs_lines.plants.kinematic_recording import record_kinematic_run
from vs_lines.record import keep_serving, paths
from vs_lines.record.viewing import Viewing, viewing_from_args

ROOT = Path(__file__).resolve().parents[1]
CELL_RUN = ["run", "--scenario", "translation", "--max-steps", "4", "--render", "fast"]
RERUN = [sys.executable, "-m", "rerun"]


def temporal_rows(path: Path) -> dict[str, int]:
    """Rows per temporal entity in a .rrd file, read with rerun's own reader (a file cut off by a stopped
    receiver has no footer: it is read as a stream)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        store = rerun.chunk.RrdReader(path).stream().collect()
    rows: dict[str, int] = {}
    for line in str(store.summary()).splitlines():
        entity, count, static = line.split()[:3]
        if static == "static=False":
            rows[entity] = rows.get(entity, 0) + int(count.removeprefix("rows="))
    return rows


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def closed_within(port: int, timeout_s: float) -> bool:
    """Whether nothing listens on ``port`` any more within ``timeout_s`` (a server's threads stop a moment after
    it is told to, later on a loaded machine)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
        except OSError:
            return True
        time.sleep(0.2)
    return False


def wait_listening(port: int, timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        with contextlib.suppress(OSError):
            socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
            return
        time.sleep(0.1)
    raise TimeoutError(f"nothing listens on port {port}")


@contextlib.contextmanager
def rerun_process(args: list[str], port: int | None = None):
    """The rerun binary, headless, stopped with Ctrl-C at the end (so that it finishes its file)."""
    process = subprocess.Popen([*RERUN, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        if port is not None:
            wait_listening(port)
        yield process
    finally:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def option_strings(parser: argparse.ArgumentParser) -> set[str]:
    return {option for action in parser._actions for option in action.option_strings}


def run_parser() -> argparse.ArgumentParser:
    return _parser()._subparsers._group_actions[0].choices["run"]


def test_run_takes_every_option_of_rerun_script_add_args():
    """`vs-lines run` accepts each option rerun's examples get from `rr.script_add_args`, under the same name."""
    theirs = argparse.ArgumentParser()
    rr.script_add_args(theirs)
    assert option_strings(theirs) - {"-h", "--help"} <= option_strings(run_parser())


@pytest.mark.parametrize("argv, expected", [
    ([], Viewing("file", path=Path("vs-lines-run.rrd"))),
    (["--headless"], Viewing("file", path=Path("vs-lines-run.rrd"))),
    (["--save", "a.rrd"], Viewing("file", path=Path("a.rrd"))),
    (["--record", "a.rrd"], Viewing("file", path=Path("a.rrd"))),
    (["--connect"], Viewing("connect")),
    (["--connect", "--url", "rerun+http://h:1/proxy"], Viewing("connect", url="rerun+http://h:1/proxy")),
    (["--spawn"], Viewing("spawn")),
    (["--serve"], Viewing("serve")),
    (["--no-record"], None),
])
def test_options_choose_the_destination(argv, expected):
    """No option keeps today's file; --save is --record; each live option replaces the file; --no-record
    records nothing."""
    assert viewing_from_args(run_parser().parse_args(argv), Path("vs-lines-run.rrd")) == expected


@pytest.mark.parametrize("argv, message", [
    (["--url", "rerun+http://h:1/proxy"], "goes with --connect"),
    (["--headless", "--spawn"], "choose one"),
    (["--save", "run.txt"], "must end in .rrd"),
])
def test_contradictory_options_are_refused(argv, message):
    """--url without --connect, --headless with --spawn and a recording not named .rrd are errors."""
    with pytest.raises(VsLinesError, match=message):
        viewing_from_args(run_parser().parse_args(argv), None)


@pytest.mark.parametrize("argv", [["--connect", "--serve"], ["--save", "a.rrd", "--stdout"],
                                  ["--no-record", "--record", "a.rrd"]])
def test_two_destinations_exit_2(argv, capsys):
    """A recording goes to one place: two destinations are a usage error."""
    with pytest.raises(SystemExit) as stop:
        main(["run", "--sim", "kinematic", *argv])
    assert stop.value.code == 2 and "not allowed with argument" in capsys.readouterr().err


def test_connect_without_a_viewer_exits_2_before_running(capsys):
    """--connect to an address where nothing listens fails at once, saying how to start a viewer."""
    url = f"rerun+http://127.0.0.1:{free_port()}/proxy"
    assert main(["run", "--sim", "kinematic", "--connect", "--url", url]) == 2
    err = capsys.readouterr()
    assert "no rerun viewer listens there" in err.err and err.out == ""


def test_a_saved_cell_run_holds_every_cycle_and_says_what_it_wrote(tmp_path, capsys):
    """`run --save F` in the cell writes a stream rerun reads back: the image, the lines, the spot, the pose
    and the plots at every cycle; stderr names the summary and the recording."""
    recording, summary_path = tmp_path / "cell.rrd", tmp_path / "cell.json"
    assert main([*CELL_RUN, "--save", str(recording), "--summary", str(summary_path)]) == 1
    out, err = capsys.readouterr()
    assert json.loads(out) == json.loads(summary_path.read_text())
    assert f"wrote {summary_path} (summary); wrote {recording} (recording)" in err
    rows = temporal_rows(recording)
    for path in (paths.IMAGE, paths.IMAGE_LINES, paths.LASER_SPOT, paths.CAMERA, paths.ORIENTATION_ERROR,
                 paths.LASER_ERROR):
        assert rows.get("/" + path, 0) >= 3, path
    # the arm: each of its bodies posed every cycle, beside the camera (the flange's last body moves with it)
    arm = {entity: count for entity, count in rows.items() if entity.startswith(f"/{paths.ARM}/")}
    assert len(arm) >= 6 and set(arm.values()) == {rows["/" + paths.CAMERA]}
    # one panel per unit: the laser's pixels are not plotted with the unitless errors
    assert not paths.LASER_ERROR.startswith(paths.ORIENTATION_ERROR.rsplit("/", 1)[0] + "/")


def test_a_cell_run_streams_live_to_a_connected_viewer(tmp_path, capsys):
    """`run --connect --url U` sends the cell run to the viewer at U (here rerun's own gRPC receiver, saving
    what arrives), image frames included; the default file is not written."""
    port, received = free_port(), tmp_path / "received.rrd"
    with rerun_process(["--port", str(port), "--save", str(received)], port):
        code = main([*CELL_RUN, "--connect", "--url", f"rerun+http://127.0.0.1:{port}/proxy",
                     "--summary", str(tmp_path / "s.json")])
    assert code == 1
    assert "sent the recording to the viewer at" in capsys.readouterr().err
    rows = temporal_rows(received)
    assert rows.get("/" + paths.IMAGE, 0) >= 3 and rows.get("/" + paths.LYAPUNOV_U, 0) >= 3


def test_stdout_carries_the_recording_and_stderr_the_summary(tmp_path):
    """`run --stdout > F`: F is a recording rerun reads; the summary line moves to stderr."""
    target = tmp_path / "piped.rrd"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    with target.open("wb") as out:
        result = subprocess.run([sys.executable, "-m", "vs_lines", "run", "--sim", "kinematic", "--scenario",
                                 "translation", "--max-steps", "30", "--stdout"], stdout=out, stderr=subprocess.PIPE,
                                text=True, env=env, timeout=120, check=False)
    assert result.returncode == 1, result.stderr
    assert json.loads(result.stderr.splitlines()[0])["steps"] == 30
    assert temporal_rows(target)["/" + paths.ORIENTATION_ERROR] == 31


def test_a_served_recording_reaches_a_late_viewer_until_ctrl_c(tmp_path):
    """A served run stays up after it ends: a viewer connecting afterwards gets all of it; Ctrl-C closes it."""
    scenario = load_scenario("translation")
    outcome = run_scenario(scenario, max_steps=20)
    grpc, web = free_port(), free_port()
    served = Viewing("serve", grpc_port=grpc, web_port=web, open_browser=False)
    record_kinematic_run(served, outcome.setup, outcome.result, outcome.T_part_desired)
    pulled = tmp_path / "pulled.rrd"
    with rerun_process(["--connect", f"rerun+http://127.0.0.1:{grpc}/proxy", "--save", str(pulled)]):
        time.sleep(4.0)
    assert temporal_rows(pulled)["/" + paths.CAMERA] == 21
    notices: list[str] = []

    def ctrl_c(seconds: float) -> None:
        raise KeyboardInterrupt

    keep_serving(notices.append, sleep=ctrl_c)
    assert f"rerun+http://127.0.0.1:{grpc}/proxy" in notices[0] and "Ctrl-C" in notices[0]
    assert closed_within(grpc, 30.0), "the served stream still listens 30 s after Ctrl-C"


def test_a_cell_run_reports_its_phases_and_teaching_frames():
    """The cell run announces building, teaching and servoing in that order; teaching counts its frames one by
    one to their known total, which grows only where teaching finds it needs more (still frames, the probe)."""
    heard: list[object] = []
    run_in_cell(load_scenario("translation"), max_steps=2, render="fast", progress=lambda *n: heard.append(n),
                on_phase=heard.append)
    phases = [event for event in heard if event in (BUILDING, TEACHING, SERVOING)]
    assert phases == [BUILDING, TEACHING, SERVOING]
    teaching = heard[heard.index(TEACHING) + 1:heard.index(SERVOING)]
    assert [done for done, _ in teaching] == list(range(1, len(teaching) + 1))
    totals = [total for _, total in teaching]
    assert totals[0] == TEACH_FRAMES and totals == sorted(totals) and teaching[-1][0] == totals[-1]
    assert heard[heard.index(SERVOING) + 1:] == [(1, 2), (2, 2)]


def port_taken(port: int) -> bool:
    with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=0.5):
        return True
    return False


def test_serve_from_the_command_line_until_ctrl_c(tmp_path):
    """`vs-lines run --serve` (rerun's default ports) serves the run to a viewer connecting after it ended,
    says where, and exits with the run's status on Ctrl-C."""
    if port_taken(9876) or port_taken(9090):
        pytest.skip("rerun's default ports 9876/9090 are in use here")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
           "BROWSER": "true"}  # webbrowser opens nothing
    process = subprocess.Popen([sys.executable, "-m", "vs_lines", "run", "--sim", "kinematic", "--scenario",
                                "translation", "--max-steps", "20", "--serve"], cwd=tmp_path, env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_listening(9876)
        pulled = tmp_path / "pulled.rrd"
        time.sleep(2.0)  # the run (20 cycles) has ended; the server stays up
        with rerun_process(["--connect", "rerun+http://127.0.0.1:9876/proxy", "--save", str(pulled)]):
            time.sleep(4.0)
    finally:
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=30)
    assert process.returncode == 1, err  # max_steps
    assert json.loads(out)["steps"] == 20 and "Ctrl-C to stop" in err
    assert temporal_rows(pulled)["/" + paths.CAMERA] == 21
