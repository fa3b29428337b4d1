"""Output safety: atomic replace only of regular files, devices and FIFOs written in place (never replaced),
outputs kept off the run's inputs and off each other, every failed write an exit 74 naming the file, strict
JSON, and a summary that survives a failed recording."""

from __future__ import annotations

import json
import os
import threading
from pathlib import Path

import pytest

from faults.harness import BAD, KINEMATIC, fingerprint, full_device, scenario_file, vs_lines
from vs_lines.errors import OutputError
from vs_lines.io import dumps, write_json


def test_summary_on_a_full_device_exits_74_and_keeps_the_node(tmp_path):
    """`--summary` on a /dev/full node: exit 74 naming it and ENOSPC; the node is still a device; the summary
    still reaches stdout."""
    full = full_device(tmp_path / "full")
    done = vs_lines(*KINEMATIC, "--summary", str(full), cwd=tmp_path)
    assert done.status == 74 and f"{full}: could not be written" in done.stderr and "ENOSPC" in done.stderr
    assert fingerprint(tmp_path) == {"full": "char device"}
    assert done.summary()["steps"] == 50


def test_summary_into_a_fifo_nobody_reads_exits_74_at_once(tmp_path):
    """`--summary` on a FIFO with no reader: exit 74 (no hang); the FIFO is kept."""
    os.mkfifo(tmp_path / "fifo")
    done = vs_lines(*KINEMATIC, "--summary", "fifo", cwd=tmp_path, timeout=60)
    assert done.status == 74 and "FIFO that no process reads" in done.stderr
    assert fingerprint(tmp_path) == {"fifo": "fifo"}


def test_summary_into_a_fifo_with_a_reader_is_written_in_place(tmp_path):
    """`--summary` on a FIFO that a process reads: the reader gets the summary; the FIFO is kept."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    received: list[str] = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_text()), daemon=True)
    reader.start()
    done = vs_lines(*KINEMATIC, "--summary", str(fifo), cwd=tmp_path, timeout=60)
    reader.join(10)
    assert done.status == 1 and json.loads(received[0])["steps"] == 50
    assert fingerprint(tmp_path) == {"fifo": "fifo"}


def test_a_symlinked_summary_keeps_its_link_and_replaces_its_target(tmp_path):
    """`--summary link` to a regular file: the link stays a link, its target holds the new summary."""
    (tmp_path / "old.json").write_text("{}")
    (tmp_path / "link.json").symlink_to("old.json")
    done = vs_lines(*KINEMATIC, "--summary", "link.json", cwd=tmp_path)
    assert done.status == 1 and os.readlink(tmp_path / "link.json") == "old.json"
    assert json.loads((tmp_path / "old.json").read_text())["steps"] == 50
    assert set(fingerprint(tmp_path)) == {"old.json", "link.json"}


@pytest.mark.parametrize("option", ["--summary", "--record"])
def test_an_output_on_the_scenario_file_exits_2_and_leaves_it(tmp_path, option):
    """`--summary` or `--record` naming the scenario file itself: exit 2 before anything runs, the scenario
    unchanged."""
    scenario = scenario_file(tmp_path, "mine.rrd" if option == "--record" else "mine.toml")
    before = fingerprint(tmp_path)
    done = vs_lines(*KINEMATIC, "--scenario", str(scenario), option, str(scenario), cwd=tmp_path)
    assert done.status == 2 and "same file as the scenario file" in done.stderr
    assert fingerprint(tmp_path) == before


def test_sweep_results_on_the_scenario_file_exits_2(tmp_path):
    """`sweep --results` naming the scenario file: exit 2, the scenario unchanged."""
    scenario = scenario_file(tmp_path)
    before = fingerprint(tmp_path)
    done = vs_lines("sweep", "--runs", "2", "--scenario", str(scenario), "--results", str(scenario), cwd=tmp_path)
    assert done.status == 2 and "same file as the scenario file" in done.stderr
    assert fingerprint(tmp_path) == before


def test_calibrate_out_on_the_scenario_file_exits_2(tmp_path):
    """`calibrate --out` naming the scenario file: exit 2 before calibrating, the scenario unchanged."""
    scenario = scenario_file(tmp_path, "mine.yaml")
    before = fingerprint(tmp_path)
    done = vs_lines("calibrate", "--scenario", str(scenario), "--out", str(scenario), cwd=tmp_path)
    assert done.status == 2 and "same file as the scenario file" in done.stderr
    assert fingerprint(tmp_path) == before


def test_summary_and_record_on_one_path_exit_2(tmp_path):
    """`--summary` and `--record` on the same path (one through a `..`): exit 2, nothing written."""
    (tmp_path / "sub").mkdir()
    done = vs_lines(*KINEMATIC, "--summary", "run.rrd", "--record", "sub/../run.rrd", cwd=tmp_path)
    assert done.status == 2 and "--record sub/../run.rrd: is the same file as --summary run.rrd" in done.stderr
    assert fingerprint(tmp_path) == {"sub": "folder"}


@pytest.mark.parametrize("bad", [False, True])
def test_results_on_a_text_file_is_refused_and_left_alone(tmp_path, bad):
    """`sweep --results` on a text file that is not a results file: exit 2 naming its first bad line, the file
    byte for byte as it was (also when the scenario is bad too)."""
    notes = tmp_path / "notes.txt"
    notes.write_text("my notes\nno newline at the end")
    before = fingerprint(tmp_path)
    scenario = ["--scenario", str(scenario_file(tmp_path, extra=BAD))] if bad else []
    before = fingerprint(tmp_path)
    done = vs_lines("sweep", "--runs", "2", "--workers", "1", *scenario, "--results", "notes.txt", cwd=tmp_path)
    assert done.status == 2 and ("max_steps" in done.stderr if bad else "line 1 is not a JSON record" in done.stderr)
    assert fingerprint(tmp_path) == before


def test_results_on_a_fifo_is_refused_at_once(tmp_path):
    """`sweep --results` on a FIFO: exit 2 (it would block forever), the FIFO kept."""
    os.mkfifo(tmp_path / "fifo")
    done = vs_lines("sweep", "--runs", "2", "--results", "fifo", cwd=tmp_path, timeout=60)
    assert done.status == 2 and "--results fifo: is a FIFO" in done.stderr
    assert fingerprint(tmp_path) == {"fifo": "fifo"}


def test_a_bad_scenario_leaves_no_results_file(tmp_path):
    """A sweep that fails on its input creates no results file."""
    scenario = scenario_file(tmp_path, extra=BAD)
    done = vs_lines("sweep", "--runs", "2", "--scenario", str(scenario), "--results", "r.jsonl", cwd=tmp_path)
    assert done.status == 2 and set(fingerprint(tmp_path)) == {"mine.toml"}


def test_a_failed_recording_keeps_the_summary_and_leaves_no_partial_file(tmp_path):
    """`--record` into a full device: exit 74 naming it; the summary file is complete; only it is left."""
    full_device(tmp_path / "run.rrd")
    done = vs_lines(*KINEMATIC, "--summary", "s.json", "--record", "run.rrd", cwd=tmp_path)
    assert done.status == 74 and "run.rrd: the recording could not be written" in done.stderr
    assert json.loads((tmp_path / "s.json").read_text())["steps"] == 50
    assert set(fingerprint(tmp_path)) == {"s.json", "run.rrd"}


def test_output_into_a_folder_is_refused(tmp_path):
    """`--summary` naming a folder: exit 2 before anything runs; the folder untouched."""
    (tmp_path / "out").mkdir()
    done = vs_lines(*KINEMATIC, "--summary", "out", cwd=tmp_path)
    assert done.status == 2 and "--summary out: is a folder" in done.stderr
    assert fingerprint(tmp_path) == {"out": "folder"}


def test_report_figure_on_a_full_device_exits_74(tmp_path):
    """`report --out DIR` whose comparison.png cannot be written: exit 74 naming it."""
    done = vs_lines("sweep", "--runs", "2", "--workers", "1", "--results", "r.jsonl", cwd=tmp_path)
    assert done.status == 0
    (tmp_path / "figures").mkdir()
    full_device(tmp_path / "figures" / "comparison.png")
    done = vs_lines("report", "r.jsonl", "--out", "figures", cwd=tmp_path)
    assert done.status == 74 and "comparison.png: could not be written" in done.stderr


def test_a_write_that_fails_leaves_the_previous_file_and_no_temporary(tmp_path, monkeypatch):
    """An error at the flush (ENOSPC) raises OutputError naming the file; the previous file is intact."""
    path = tmp_path / "summary.json"
    write_json(path, {"status": "converged"})

    def disk_full(descriptor):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", disk_full)
    with pytest.raises(OutputError, match=r"summary.json: could not be written: No space left on device \(ENOSPC\)"):
        write_json(path, {"status": "max_steps"})
    assert json.loads(path.read_text()) == {"status": "converged"} and fingerprint(tmp_path).keys() == {"summary.json"}


def test_calibration_write_on_a_full_disk_leaves_no_empty_yaml(tmp_path, monkeypatch):
    """`write_calibration` on a full disk raises OutputError and leaves no 0-byte YAML."""
    import numpy as np

    from vs_lines.geometry.calibration import CameraCalibration
    from vs_lines.vision.calibration_file import write_calibration

    calibration = CameraCalibration(np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]]), (0.0,) * 5, 640, 480)
    monkeypatch.setattr(os, "fsync", lambda descriptor: (_ for _ in ()).throw(OSError(28, "No space left")))
    with pytest.raises(OutputError, match="cam.yaml"):
        write_calibration(tmp_path / "cam.yaml", calibration)
    assert fingerprint(tmp_path) == {}


def test_json_written_is_strict():
    """Non-finite numbers become null (numpy's too): no NaN or Infinity token is ever written."""
    import numpy as np

    text = dumps({"a": float("nan"), "b": [float("inf"), 1.5], "c": np.float64("-inf"), "d": np.array([1.0, np.nan]),
                  "e": True, "f": 3})
    assert json.loads(text, parse_constant=lambda token: pytest.fail(f"{token} written")) == {
        "a": None, "b": [None, 1.5], "c": None, "d": [1.0, None], "e": True, "f": 3}


def test_every_file_a_kinematic_run_writes_is_strict_json(tmp_path):
    """The summary file and stdout parse with a strict parser."""
    done = vs_lines(*KINEMATIC, "--summary", "s.json", cwd=tmp_path)
    strict = {"parse_constant": lambda token: pytest.fail(f"{token} written")}
    assert json.loads(Path(tmp_path / "s.json").read_text(), **strict) == json.loads(done.stdout, **strict)
