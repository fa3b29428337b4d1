"""The flat API (`import vs_lines as vsl`): each call gives what its command prints (`to_dict()` is the JSON
summary, the same figures), one `Status` type for every status, and `Scenario.load` / `.replace` as the command
line's --scenario and overrides."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

import vs_lines as vsl
from vs_lines.cli import main
from vs_lines.loop.loop import Status as LoopStatus

VOLATILE = {"timing_ms", "runs_per_s", "results"}  # measured time, and where the command put its file


def same(api: dict, cli: dict) -> None:
    """Two summaries agree on every key and figure (timings and the results path left out)."""
    assert set(api) == set(cli)
    for key in set(api) - VOLATILE:
        assert json.dumps(api[key], sort_keys=True) == json.dumps(cli[key], sort_keys=True), key


def test_run_is_vs_lines_run(capsys):
    """vsl.run on the kinematic plant gives `vs-lines run --sim kinematic`'s summary, its status a vsl.Status."""
    scenario = vsl.Scenario.load("translation")
    result = vsl.run(scenario, plant="kinematic", law="pbvs", max_steps=1500)
    assert main(["run", "--sim", "kinematic", "--scenario", "translation", "--controller", "pbvs",
                 "--max-steps", "1500"]) == 0
    same(result.to_dict(), json.loads(capsys.readouterr().out.strip().splitlines()[-1]))
    assert result.status is vsl.Status.CONVERGED and isinstance(result.status, vsl.Status)
    assert result.to_dict() is not result.summary  # a copy: the caller may change it
    assert result.outcome.status[0] == LoopStatus.CONVERGED


def test_sweep_is_vs_lines_sweep(tmp_path, capsys):
    """vsl.sweep writes the same results lines and gives the same final summary as `vs-lines sweep`."""
    result = vsl.sweep(vsl.load("complex"), ("plucker", "line-ibvs"), runs=3, results=tmp_path / "api.jsonl",
                       workers=1, seed=4)
    assert main(["sweep", "--scenario", "complex", "--controller", "plucker", "--controller", "line-ibvs",
                 "--runs", "3", "--workers", "1", "--seed", "4", "--results", str(tmp_path / "cli.jsonl")]) == 0
    same(result.to_dict(), json.loads(capsys.readouterr().out.strip().splitlines()[-1]))
    assert result.status is None and result.to_dict()["runs"] == 6
    lines = [(tmp_path / f"{name}.jsonl").read_text().splitlines() for name in ("api", "cli")]
    assert [json.loads(x)["steps"] for x in lines[0]] == [json.loads(x)["steps"] for x in lines[1]]


def test_every_status_a_summary_reports_is_one_status_type():
    """Status holds the loop's statuses (not `running`, which no summary reports), the replay's and the weld's,
    each equal to its string (a StrEnum: summaries compare as before)."""
    values = {status.value for status in vsl.Status}
    assert {s.value for s in LoopStatus} - {"running"} <= values
    assert {"tracked", "welded", "not_welded"} <= values and "running" not in values
    assert vsl.Status("max_steps") == "max_steps"
    with pytest.raises(ValueError):
        vsl.Status("done")


def test_scenario_replace_is_the_command_lines_overrides():
    """replace(scene=, imaging=, robot=, require_mm=, require_deg=) sets what --scene, --imaging, --robot,
    --require-mm and --require-deg set; None leaves the scenario's; a bad value names its option."""
    base = vsl.Scenario.load("complex")
    changed = base.replace(scene="shop", imaging="harsh", robot="ur10", require_mm=0.2, require_deg=0.05)
    assert changed.values["scene"]["preset"] == "shop" and changed.values["imaging"]["preset"] == "harsh"
    assert changed.values["robot"]["model"] == "ur10"
    assert math.isclose(changed.values["control"]["required_accuracy_mm"], 0.2)
    assert base.replace().values == base.values
    with pytest.raises(vsl.VsLinesError, match="--imaging"):
        base.replace(imaging="hd")


def test_import_vs_lines_stays_light():
    """`import vs_lines` and the flat API's names load neither MuJoCo, OpenCV, Pinocchio nor rerun."""
    import subprocess
    import sys

    code = ("import sys, vs_lines as vsl; vsl.Scenario, vsl.run, vsl.Status; "
            "print(sorted({'mujoco', 'cv2', 'pinocchio', 'rerun'} & set(sys.modules)))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True,
                          cwd=Path(__file__).resolve().parents[1])
    assert done.stdout.strip() == "[]"


def test_weld_is_vs_lines_weld(tmp_path):
    """vsl.weld reaches the junction and welds the chosen seam: its summary is the reach's with `seams` and
    `welded` (as `vs-lines weld` writes it), each seam's status a vsl.Status, the WeldRun kept as the outcome."""
    result = vsl.weld(vsl.load("translation"), seams=("x",), speed_mm_s=20.0, playback="cad", render="fast")
    summary = result.to_dict()
    assert result.status is vsl.Status.CONVERGED and summary["welded"] is True
    assert [vsl.Status(seam["status"]) for seam in summary["seams"]] == [vsl.Status.WELDED]
    assert [weld.name for weld in result.outcome.welds] == ["x"]
