"""The closed loop in the MuJoCo cell, from rendered images: the built-in scenarios converge to the taught
pose, translation does not rotate, depth control moves on a straight line, and `vs-lines run` as users run it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from vs_lines.cli import main
from vs_lines.config.scenario import load_scenario
from vs_lines.control.laws import law_spec
from vs_lines.loop.run_cell import teach_and_servo
from vs_lines.loop.setups import cell_loop
from vs_lines.plants import cell_run

POSITION_TOL_M, ANGLE_TOL_DEG, LASER_TOL_PX = 0.5e-3, 0.05, 0.2


def servo_in_cell(name: str, render: str | None = None):
    """Run scenario ``name`` in the cell (the render profile: the scenario's, progressive and rendering ahead,
    unless given); return the result and the camera positions of every cycle."""
    scenario = load_scenario(name)
    positions, omegas = [], []

    def log(step: cell_run.CellStep) -> None:
        positions.append(step.T_world_camera[:3, 3])
        omegas.append(np.abs(step.command.screw[3:]).max())

    result = teach_and_servo(scenario, cell_loop(scenario, render=render), on_step=log).result
    return result, np.array(positions), np.array(omegas)


@pytest.mark.parametrize("name", ["translation", "rotation", "simulation", "complex_equal_gains"])
def test_scenarios_converge_from_rendered_images(name):
    """Each built-in scenario (complex: see the default run below) reaches the taught pose within 0.5 mm and
    0.05° within its step budget, no line lost."""
    result, _, _ = servo_in_cell(name)
    assert result.status == "converged", result.message
    assert result.translation_error_m < POSITION_TOL_M
    assert np.degrees(result.rotation_error_rad) < ANGLE_TOL_DEG
    assert result.errors.laser_px < LASER_TOL_PX and result.lines_lost == 0


def test_pure_translation_keeps_rotation_at_image_noise():
    """Partial decoupling in the cell: pure translation commands |ω| ≤ 0.02 rad/s (image noise only)."""
    result, _, omegas = servo_in_cell("translation", render="fast")
    assert result.status == "converged"
    assert omegas.max() < 0.02


def test_depth_control_alone_moves_on_a_straight_line():
    """From the right partial pose 5 cm too far, the camera moves along the line of sight (deviation < 1 mm)."""
    result, positions, _ = servo_in_cell("depth", render="fast")
    axis = (positions[-1] - positions[0]) / np.linalg.norm(positions[-1] - positions[0])
    offsets = positions - positions[0]
    deviation = np.linalg.norm(offsets - np.outer(offsets @ axis, axis), axis=1)
    assert result.status == "converged"
    assert np.linalg.norm(positions[-1] - positions[0]) > 0.04
    assert deviation.max() < 1e-3


def test_default_run_as_users_run_it(tmp_path, monkeypatch, capsys):
    """`vs-lines run` with no arguments servoes `complex` in the cell, writes vs-lines-run.rrd and
    vs-lines-run.json, and exits 0 within 0.5 mm and 0.05° of the taught pose."""
    monkeypatch.chdir(tmp_path)
    assert main(["run"]) == 0
    summary = json.loads((tmp_path / "vs-lines-run.json").read_text())
    assert summary == json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["scenario"] == "complex" and summary["sim"] == "mujoco" and summary["status"] == "converged"
    assert summary["final"]["translation_error_m"] < POSITION_TOL_M
    assert summary["final"]["rotation_error_deg"] < ANGLE_TOL_DEG
    assert summary["final"]["laser_error_px"] < LASER_TOL_PX and summary["lines_lost"] == 0
    assert all(summary["timing_ms"][k] > 0 for k in ("render", "vision", "control", "robot", "physics", "cycle"))
    assert (tmp_path / "vs-lines-run.rrd").stat().st_size > 100_000


def test_a_baseline_servoes_from_rendered_images():
    """The baselines run in the cell from the same frames (PBVS: the pose from the §4.4 edge directions and
    the calibrated laser) and reach the taught pose."""
    scenario = load_scenario("complex")
    result = teach_and_servo(scenario, cell_loop(scenario, controller="pbvs")).result
    assert result.status == "converged", result.message
    assert np.degrees(result.rotation_error_rad) < ANGLE_TOL_DEG
    assert result.translation_error_m < POSITION_TOL_M and result.errors.laser_px < LASER_TOL_PX


def test_line_ibvs_in_the_cell_stops_when_its_lines_settle_and_names_what_it_leaves_free():
    """(ρ, θ) line IBVS controls 5 DoF: from rendered images it converges on its lines (no laser) and the
    summary names the depth along u̲_l as free."""
    scenario = load_scenario("translation")
    run = teach_and_servo(scenario, cell_loop(scenario, controller="line-ibvs", max_steps=2000))
    assert run.result.status == "converged", run.result.message
    assert run.result.steps < 2000 and np.degrees(run.result.rotation_error_rad) < ANGLE_TOL_DEG
    assert "u_l" in law_spec("line-ibvs").free


def test_sensor_noise_converges_at_its_floor(tmp_path):
    """σ = 5 grey levels on every frame: teaching measures a floor that is well above the ideal render's, the
    stop rule follows it, and the run ends converged within the goal."""
    path = tmp_path / "noisy.toml"
    path.write_text(Path(load_scenario("translation").source).read_text() + "\n[imaging]\nnoise_sigma = 5.0\n")
    scenario = load_scenario(path)
    run = teach_and_servo(scenario, cell_loop(scenario))
    assert run.result.status == "converged", run.result.message
    assert run.teaching.floor.orientation > 5e-4 and run.result.tolerances.orientation == run.teaching.floor.orientation
    assert run.result.translation_error_m < POSITION_TOL_M
    assert np.degrees(run.result.rotation_error_rad) < ANGLE_TOL_DEG


def test_an_industrial_camera_converges_on_translation(tmp_path):
    """[imaging] preset = "industrial" (noise, defocus, barrel distortion undone by the vision, one frame late):
    teaching measures its floor, and the run converges within 0.5 mm and 0.05° of the taught pose."""
    path = tmp_path / "industrial.toml"
    path.write_text(Path(load_scenario("translation").source).read_text() + '\n[imaging]\npreset = "industrial"\n')
    scenario = load_scenario(path)
    run = teach_and_servo(scenario, cell_loop(scenario))
    assert run.result.status == "converged", run.result.message
    assert run.result.translation_error_m < POSITION_TOL_M
    assert np.degrees(run.result.rotation_error_rad) < ANGLE_TOL_DEG
