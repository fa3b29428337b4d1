"""The `vs-lines` command line: exit statuses, the summary JSON of docs/architecture.md, bad input."""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import vs_lines
from vs_lines.cli import (
    EXIT_BAD_INPUT,
    EXIT_CLOSED_PIPE,
    EXIT_CONVERGED,
    EXIT_INTERRUPTED,
    EXIT_NOT_CONVERGED,
    EXIT_TERMINATED,
    EXIT_WRITE_FAILED,
    main,
)

ROOT = Path(__file__).resolve().parents[1]
SUMMARY_KEYS = {"scenario", "sim", "controller", "activation", "status", "converged", "steps", "sim_time_s",
                "final", "timing_ms", "lines_lost"}
FINAL_KEYS = {"orientation_error", "image_error", "laser_error_px", "translation_error_m", "rotation_error_deg"}
TIMING_KEYS = {"render", "vision", "control", "robot", "physics", "cycle"}


def test_run_converges_and_writes_the_summary(tmp_path, capsys):
    """`run --sim kinematic --scenario translation --summary F` exits 0 and writes the documented JSON."""
    path = tmp_path / "summary.json"
    code = main(["run", "--sim", "kinematic", "--scenario", "translation", "--activation", "sequential",
                 "--summary", str(path)])
    summary = json.loads(path.read_text())
    assert code == 0
    assert SUMMARY_KEYS <= set(summary) and FINAL_KEYS == set(summary["final"])
    assert TIMING_KEYS <= set(summary["timing_ms"])
    assert summary["status"] == "converged" and summary["converged"] is True
    assert summary["activation"] == "sequential" and summary["scenario"] == "translation"
    assert summary["final"]["translation_error_m"] < 1e-6
    assert summary["sim_time_s"] == pytest.approx(summary["steps"] * 0.02)
    laser = summary["laser"]  # k of eq (51) and the spot's spread over the 2 cm teaching motion
    assert laser["teaching_motion_m"] == pytest.approx(0.02) and laser["teaching_spread_px"] >= 1.0
    assert laser["teaching_spread_px"] == pytest.approx(laser["k_px_per_m"] * 0.02) and summary["feature_filter_s"] == 0
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1]) == summary


def test_run_out_of_steps_exits_1(capsys):
    """A run that stops on its step budget exits 1 with status max_steps."""
    assert main(["run", "--sim", "kinematic", "--scenario", "complex", "--max-steps", "5"]) == 1
    assert json.loads(capsys.readouterr().out)["status"] == "max_steps"


@pytest.mark.parametrize(
    "argv, message",
    [
        (["run", "--scenario", "nope"], "neither a built-in name"),
        (["run", "--scenario", "complx"], "did you mean 'complex'?"),
        (["weld", "--scenario", "translaton"], "did you mean 'translation'?"),
        (["run", "--sim", "kinematic", "--summary", "/nonexistent-dir/s.json"], "--summary"),
        (["run", "--summary", "/nonexistent-dir/s.json"], "--summary"),
        (["run", "--record", "/nonexistent-dir/r.rrd"], "--record"),
    ],
)
def test_bad_input_exits_2_with_a_message(argv, message, capsys):
    """Bad scenarios, unavailable simulators and unwritable outputs exit 2 before any work, naming the problem."""
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_a_misspelt_law_gets_a_did_you_mean(capsys):
    """`--controller pvbs` (on run, weld, sweep, track): exit 2 naming the law it is close to, and the valid ones."""
    for command in ("run", "weld", "sweep", "track"):
        with pytest.raises(SystemExit) as info:
            main([command, "--controller", "pvbs"] + (["x.rrd"] if command == "track" else []))
        assert info.value.code == 2
        assert "'pvbs': not a law (did you mean 'pbvs'?" in capsys.readouterr().err, command


@pytest.mark.parametrize("argv", [["run", "--max-steps", "0"], ["run", "--controller", "magic"], ["fly"]])
def test_bad_options_exit_2(argv, capsys):
    """argparse rejects malformed options with exit status 2 and the valid choices."""
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert "error" in capsys.readouterr().err


def test_scenarios_lists_the_builtins(capsys):
    """`vs-lines scenarios` prints one line per built-in scenario, the descriptions in one column (the longest
    name, complex_equal_gains, used to push its own out of line)."""
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [line.split()[0] for line in lines]
    assert {"translation", "rotation", "complex", "complex_equal_gains"} <= set(names)
    columns = {len(line) - len(line[len(name):].lstrip()) for line, name in zip(lines, names, strict=True)}
    assert len(columns) == 1


def test_a_closed_output_pipe_ends_quietly_with_141():
    """`vs-lines scenarios | head -1`: the reader has gone, so the command stops without a traceback and exits
    128 + SIGPIPE, as a shell reports for any writer whose reader went away."""
    read_end, write_end = os.pipe()
    os.close(read_end)  # every write to the pipe now fails with EPIPE
    try:
        done = subprocess.run([sys.executable, "-c", "import sys; from vs_lines.cli import main; sys.exit(main())",
                               "scenarios"], stdout=write_end, stderr=subprocess.PIPE, text=True, timeout=120,
                              env={**os.environ, "PYTHONPATH": str(ROOT)})
    finally:
        os.close(write_end)
    assert (done.returncode, done.stderr) == (EXIT_CLOSED_PIPE, "") == (141, "")


def test_help_lists_every_exit_status(capsys):
    """`vs-lines --help` ends with the exit statuses, each on its line, and names every status of exit 1."""
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    lines = capsys.readouterr().out.split("exit status:\n")[1].splitlines()
    statuses = [EXIT_CONVERGED, EXIT_NOT_CONVERGED, EXIT_BAD_INPUT, EXIT_WRITE_FAILED, EXIT_INTERRUPTED,
                EXIT_CLOSED_PIPE, EXIT_TERMINATED]
    starts = [line.split()[0] for line in lines if not line.startswith("       ")]  # a long line's rest indented
    assert [int(start) for start in starts] == statuses == [0, 1, 2, 74, 130, 141, 143]
    text = " ".join(" ".join(lines).split())
    assert "accuracy_not_reached" in text and "ambiguous_view" in text
    for command in ("run", "weld", "track", "sweep", "report", "snapshot", "calibrate", "scenarios"):
        assert re.search(rf"[(:,] ?{command}[),:]", text), command  # every command's meaning of 0 (and 1)


def test_snapshot_writes_both_images(tmp_path, capsys):
    """`vs-lines snapshot --out DIR` writes camera.png and cell.png (640×480) and prints their paths."""
    import cv2

    assert main(["snapshot", "--out", str(tmp_path / "shots")]) == 0
    for name in ("camera.png", "cell.png"):
        image = cv2.imread(str(tmp_path / "shots" / name))
        assert image is not None and image.shape == (480, 640, 3) and image.std() > 10
    assert len(capsys.readouterr().out.splitlines()) == 2


def test_snapshot_of_a_scenario_is_its_taught_view(tmp_path, capsys):
    """`snapshot --scenario S` shows S's cell from S's taught pose: another scenario's taught view is another
    picture, and the taught camera sees the trihedron (the vision detects it in camera.png)."""
    import cv2

    from vs_lines.vision import Tracker

    for name in ("complex", "translation"):
        assert main(["snapshot", "--scenario", name, "--out", str(tmp_path / name)]) == 0
    images = [cv2.imread(str(tmp_path / name / "camera.png"))[..., ::-1] for name in ("complex", "translation")]
    K = np.array([[415.69219381653056, 0, 319.5], [0, 415.69219381653056, 239.5], [0, 0, 1]])
    seen = [Tracker(K).track(np.ascontiguousarray(image)) for image in images]
    assert all(result.ok for result in seen)
    # the same view direction from 0.6 and 0.5 m: the laser spot lands elsewhere on its image line
    assert np.linalg.norm(seen[0].spot_px - seen[1].spot_px) > 3.0
    capsys.readouterr()


def test_snapshot_refuses_a_file_as_folder(tmp_path, capsys):
    """--out naming an existing file exits 2 with a message."""
    target = tmp_path / "file.txt"
    target.write_text("x")
    assert main(["snapshot", "--out", str(target)]) == 2
    assert "not a folder" in capsys.readouterr().err


@pytest.mark.parametrize("controller", ["point-ibvs", "pbvs", "line-ibvs"])
def test_baseline_controllers_run_from_the_command_line(controller, capsys):
    """--controller picks the law; each converges on its own features. (ρ, θ) line IBVS controls 5 DoF: it
    stops when its lines have converged, names the depth along the junction's line of sight as free, and the
    camera is still off the taught pose there."""
    assert main(["run", "--sim", "kinematic", "--scenario", "complex", "--controller", controller,
                 "--max-steps", "3000"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["controller"] == controller and summary["status"] == "converged"
    if controller == "line-ibvs":
        assert summary["controls"] == ["orientation", "image"] and "u_l" in summary["free"]
        assert summary["final"]["translation_error_m"] > 0.05 and summary["steps"] < 3000
    else:
        assert summary["free"] == "" and summary["final"]["translation_error_m"] < 1e-6


def test_version_option_prints_the_version(capsys):
    """`vs-lines --version` exits 0 after printing `vs-lines <version>`."""
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"vs-lines {vs_lines.__version__}"


def test_the_version_is_pyprojects_and_the_changelogs_newest_release():
    """One version: pyproject.toml declares it, the installed package reports it (`--version`), and it is the
    newest release CHANGELOG.md describes (Keep a Changelog: `## [X.Y.Z] - date` under `## [Unreleased]`)."""
    import re
    import tomllib

    root = Path(__file__).resolve().parents[1]
    declared = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]
    changelog = (root / "CHANGELOG.md").read_text(encoding="utf-8")
    releases = re.findall(r"^## \[(\d+\.\d+\.\d+)\] - \d{4}-\d{2}-\d{2}$", changelog, re.MULTILINE)
    assert vs_lines.__version__ == declared == releases[0]


def test_version_and_python_dash_m(tmp_path):
    """`vs-lines --version` prints vs_lines.__version__; `python -m vs_lines` is the same program."""
    root = Path(__file__).resolve().parents[1]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")])}
    for args in (["--version"], ["scenarios"]):
        result = subprocess.run([sys.executable, "-m", "vs_lines", *args], cwd=tmp_path, env=env,
                                capture_output=True, text=True, timeout=120, check=False)
        assert result.returncode == 0, result.stderr
        if args == ["--version"]:
            assert result.stdout.strip() == f"vs-lines {vs_lines.__version__}"
        else:
            assert "complex" in result.stdout


def test_what_the_commands_write_by_default_is_never_committed():
    """The default outputs of run, weld and sweep (written where the command runs, the repository's root in the
    quick start) match a .gitignore pattern, and none is in the repository: the quick start leaves `git status`
    clean."""
    import fnmatch

    from vs_lines.cli import CELL_RECORDING, CELL_SUMMARY, WELD_RECORDING, WELD_SUMMARY, _parser

    sweep = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction)).choices["sweep"]
    results = next(a.default for a in sweep._actions if "--results" in a.option_strings)
    patterns = [line.strip() for line in (ROOT / ".gitignore").read_text(encoding="utf-8").splitlines()
                if line.strip() and not line.startswith("#")]
    for path in (CELL_SUMMARY, CELL_RECORDING, WELD_SUMMARY, WELD_RECORDING, results):
        assert any(fnmatch.fnmatch(path.name, pattern) for pattern in patterns), path
        assert not (ROOT / path).exists() or not _tracked(ROOT / path), path


def _tracked(path: Path) -> bool:
    """Whether git tracks ``path`` (False outside a git checkout)."""
    done = subprocess.run(["git", "ls-files", "--error-unmatch", path.name], cwd=path.parent, capture_output=True,
                          check=False)
    return done.returncode == 0


def test_calibration_option_tells_the_cell_another_file_and_the_summary_names_it(tmp_path, capsys):
    """`--calibration FILE` replaces the scenario's [camera] calibration (a path from the working folder): the
    summary's `camera` names the simulated camera and the file it was told, with the file's intrinsics; on the
    kinematic plant the option is bad input (exit 2)."""
    calibrated = ROOT / "examples" / "calibrated_camera"
    nominal = calibrated / "nominal.yaml"
    summary = tmp_path / "s.json"
    assert main(["run", "--scenario", str(calibrated / "camera.toml"), "--calibration", os.path.relpath(nominal),
                 "--max-steps", "3", "--render", "fast", "--no-record", "--summary", str(summary)]) in (0, 1)
    camera = json.loads(summary.read_text())["camera"]
    assert (camera["fx"], camera["fy"], camera["cx"], camera["cy"]) == (530.0, 500.0, 304.5, 254.5)
    told = camera["calibration"]
    assert told["file"] == str(nominal.resolve()) and abs(told["fx"] - 415.692194) < 1e-6
    assert told["distortion"] == [0.0] * 5 and told["hand_eye"] is False
    capsys.readouterr()
    assert main(["run", "--sim", "kinematic", "--calibration", str(nominal)]) == 2
    assert "the calibration is the cell camera's" in capsys.readouterr().err
