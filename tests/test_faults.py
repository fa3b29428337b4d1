"""Faults end cleanly: malformed scenarios, lost edges, a missing laser spot, an arm that cannot follow,
non-finite values and Ctrl-C each give their status, message and files — never a traceback."""

from __future__ import annotations

import dataclasses
import errno
import json
import os
import string
from pathlib import Path

import numpy as np
import pytest
import rerun.chunk
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vs_lines.cli import main
from vs_lines.config.scenario import SCHEMA, load_scenario
from vs_lines.control.laws import LAWS, law_spec
from vs_lines.errors import OutputError, ScenarioError
from vs_lines.io import write_json
from vs_lines.loop.setups import cell_config, cell_loop, kinematic_setup
from vs_lines.plants import cell_run
from vs_lines.plants.cell_plant import Camera, CellPlant
from vs_lines.plants.kinematic_run import simulate

# --- scenario files -------------------------------------------------------------------------------------------

names = st.sampled_from([k for keys in SCHEMA.values() for k in keys] + ["bogus", "distanse", ""])
values = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True), st.booleans(),
                   st.text(string.printable, max_size=8),
                   st.lists(st.one_of(st.floats(-5, 5), st.integers(-3, 3), st.text(max_size=2)), max_size=4))
tables = st.dictionaries(names, values, max_size=6)
documents = st.dictionaries(st.sampled_from(list(SCHEMA) + ["extra"]), tables, max_size=6)


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return {float("inf"): "inf", float("-inf"): "-inf"}.get(value, "nan" if value != value else repr(value))
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return json.dumps(value) if isinstance(value, str) else str(value)


def render_toml(document: dict) -> str:
    lines = []
    for section, table in document.items():
        if section:
            lines.append(f"[{section}]")
        lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(documents)
def test_random_scenarios_load_or_fail_cleanly(tmp_path, document):
    """Random documents, right and wrong keys and types: a Scenario, or a ScenarioError naming the file."""
    path = tmp_path / "random.toml"
    path.write_text(render_toml(document), encoding="utf-8")
    try:
        scenario = load_scenario(path)
        scenario.desired_pose(), scenario.initial_pose(), kinematic_setup(scenario), cell_loop(scenario)
    except ScenarioError as error:
        assert str(path) in str(error)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=200))
def test_malformed_files_exit_2_from_the_command_line(tmp_path, capsys, blob):
    """Arbitrary bytes as a scenario file: exit 2 with a message, or a valid run (exit 0/1), never a traceback."""
    path = tmp_path / "blob.toml"
    path.write_bytes(blob)
    code = main(["run", "--sim", "kinematic", "--scenario", str(path), "--max-steps", "2"])
    assert code in (0, 1, 2)
    if code == 2:
        assert "vs-lines: error:" in capsys.readouterr().err


def test_summary_write_is_atomic(tmp_path, monkeypatch):
    """A failed write (ENOSPC at the flush) names the file, leaves the previous summary intact and no temporary
    file behind."""
    path = tmp_path / "summary.json"
    write_json(path, {"status": "converged"})

    def disk_full(descriptor):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", disk_full)
    with pytest.raises(OutputError, match="summary.json.*ENOSPC"):
        write_json(path, {"status": "max_steps"})
    assert json.loads(path.read_text()) == {"status": "converged"} and len(list(tmp_path.iterdir())) == 1


def test_ctrl_c_in_the_kinematic_simulator_ends_as_interrupted():
    """Ctrl-C during a kinematic run returns the run as interrupted, with its errors so far."""
    scenario = load_scenario("complex")

    def interrupt(done: int, total: int) -> None:
        if done == 10:
            raise KeyboardInterrupt

    result = simulate(kinematic_setup(scenario), scenario.desired_pose(), scenario.initial_pose(), progress=interrupt)
    assert result.status[0] == "interrupted" and result.steps[0] in (9, 10)  # the step under way may not count
    assert str(result.message[0]).endswith(f"at step {int(result.steps[0])}")


def test_ctrl_c_while_a_frame_is_measured_reports_the_step_it_reached(monkeypatch):
    """Ctrl-C during cycle 10's measurement (a render, in the cell): the run reached step 9, and its message
    says so (it named the cycle under way, one more than the summary's steps)."""
    import vs_lines.loop.loop as loop_module

    scenario = load_scenario("complex")
    measure, calls = loop_module._measure, []

    def measured(*args, **kwargs):
        calls.append(1)
        if len(calls) == 11:  # cycle 10
            raise KeyboardInterrupt
        return measure(*args, **kwargs)

    monkeypatch.setattr(loop_module, "_measure", measured)
    result = simulate(kinematic_setup(scenario), scenario.desired_pose(), scenario.initial_pose())
    assert result.status[0] == "interrupted" and int(result.steps[0]) == 9
    assert str(result.message[0]).endswith("at step 9")


# --- the closed loop in the cell ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def taught():
    """A cell session taught at the translation scenario's pose (fast profile), shared by the fault tests."""
    scenario = load_scenario("translation")
    config, loop = cell_config(scenario), cell_loop(scenario, render="fast", max_steps=600)
    session = cell_run.open_session(config, "fast", render_ahead=False)  # painted() replaces renderer.render
    T_world_part = config.part.T_world_part
    teaching = cell_run.teach(session, T_world_part @ scenario.desired_pose())
    yield session, loop, teaching, T_world_part @ scenario.initial_pose()
    session.renderer.close()


def painted(session, box, frames):
    """Make the renderer paint ``box`` (x0, y0, x1, y1) grey on the frames whose index is in ``frames``."""
    render, count = session.renderer.render, [0]

    def render_with_occluder():
        image = render().copy()
        if count[0] in frames:
            x0, y0, x1, y1 = box
            image[y0:y1, x0:x1] = 128
        count[0] += 1
        return image

    return render_with_occluder


def above_junction(teaching) -> tuple[int, int, int, int]:
    """A box over the vertical (z) edge, from the top of the image to just above the taught junction [px]."""
    x, y = teaching.vision.junction_px.astype(int)
    return x - 80, 0, x + 80, y - 3


def test_an_occluded_edge_stops_the_run_as_lost_features(taught, monkeypatch):
    """The vertical edge hidden from frame 3 on: lost_features naming the edge, the edge counted as lost; the
    painted occluder is not the arm, so no self-occlusion is reported."""
    session, loop, teaching, initial = taught
    monkeypatch.setattr(session.renderer, "render", painted(session, above_junction(teaching), range(3, 10**6)))
    result = cell_run.servo(session, loop, teaching, initial)
    assert result.status == "lost_features" and result.steps in (3, 4)  # within a frame of the occlusion
    assert "edge z" in result.message and result.lines_lost == 1
    assert result.self_occlusion == "" and "self-occlusion" not in result.message


def test_an_edge_that_comes_back_is_redetected_when_configured(taught, monkeypatch):
    """With lost_cycles = 20, an edge hidden for 5 frames is waited for, re-detected, and the run converges."""
    session, loop, teaching, initial = taught
    monkeypatch.setattr(session.renderer, "render", painted(session, above_junction(teaching), range(3, 8)))
    result = cell_run.servo(session, dataclasses.replace(loop, lost_cycles=20), teaching, initial)
    assert result.status == "converged" and result.lost_cycles in (4, 5)  # the first hidden frame may track


def test_a_missing_laser_spot_pauses_depth_control_only(taught, monkeypatch):
    """Without the spot for 40 frames the lines still servo; depth resumes after; the summary counts them."""
    session, loop, teaching, initial = taught
    track, count = session.tracker.track, [0]

    def track_without_spot(image):
        result = track(image)
        count[0] += 1
        if count[0] <= 40:
            features = dataclasses.replace(result.features, laser=np.array(np.nan))
            return result._replace(features=features, spot_px=np.full(2, np.nan))
        return result

    monkeypatch.setattr(session.tracker, "track", track_without_spot)
    result = cell_run.servo(session, loop, teaching, initial)
    assert result.status == "converged" and result.laser_missing_cycles == 40


class BlockedArm(CellPlant):
    """A cell whose arm follows 1 % of every screw (a joint at its limit)."""

    def apply(self, screw, dt):
        super().apply(np.zeros_like(screw), dt)
        return np.array([0.01]), ("position limit: elbow_joint at 3.12 rad",)


def test_an_arm_that_cannot_follow_ends_as_unreachable(taught):
    """A screw scaled to 1 % for 25 cycles (a joint at its limit) ends as unreachable, with the reason."""
    session, loop, teaching, initial = taught
    plant = BlockedArm(session.cell, session.robot, session.camera, session.tracker, loop)
    result = cell_run.servo(session, loop, teaching, initial, plant=plant)
    assert result.status == "unreachable" and result.steps == 24 and "elbow_joint" in result.message


def test_a_non_finite_screw_ends_as_diverged_with_its_step(taught):
    """A law whose output is NaN at step 4 ends the run as diverged at step 4."""
    session, loop, teaching, initial = taught
    paper, count = LAWS["plucker"], [0]

    def law_with_nan(current, desired, context):
        command = paper.command(current, desired, context)
        count[0] += 1
        return command._replace(screw=np.full_like(command.screw, np.nan)) if count[0] == 5 else command

    broken = dataclasses.replace(loop, controller=law_spec(law_with_nan))
    result = cell_run.servo(session, broken, teaching, initial)
    assert result.status == "diverged" and "step 4" in result.message


def test_ctrl_c_in_the_cell_writes_the_summary_and_closes_the_recording(tmp_path, monkeypatch, capsys):
    """Ctrl-C during `vs-lines run`: exit 130, summary status interrupted, a readable recording."""
    frame, servo, count = Camera.frame, cell_run.servo, [0]

    def servoing(*args, **kwargs):  # teaching is over: count the servo's frames
        count[0] = 1
        return servo(*args, **kwargs)

    def frame_then_interrupt(camera):
        count[0] += count[0] > 0
        if count[0] == 20:
            raise KeyboardInterrupt
        return frame(camera)

    monkeypatch.setattr(cell_run, "servo", servoing)
    monkeypatch.setattr(Camera, "frame", frame_then_interrupt)
    summary_path, record_path = tmp_path / "s.json", tmp_path / "r.rrd"
    assert main(["run", "--scenario", "translation", "--render", "fast", "--summary", str(summary_path),
                 "--record", str(record_path)]) == 130
    summary = json.loads(summary_path.read_text())
    assert summary["status"] == "interrupted" and "Ctrl-C" in summary["message"]
    assert "/world/camera" in str(rerun.chunk.RrdReader(record_path).store().summary())


def test_unreachable_taught_pose_exits_2(tmp_path, capsys):
    """A taught pose out of the arm's reach is bad input: exit 2 with a message, before servoing."""
    path = tmp_path / "far.toml"
    path.write_text(Path(load_scenario("translation").source).read_text().replace("distance = 0.5", "distance = 3.0"))
    assert main(["run", "--scenario", str(path), "--summary", str(tmp_path / "s.json"),
                 "--record", str(tmp_path / "r.rrd")]) == 2
    assert "reach" in capsys.readouterr().err
