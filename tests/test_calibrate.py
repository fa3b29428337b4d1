"""vs-lines calibrate: a chessboard in the cell, shown to the camera by the arm; intrinsics, distortion and
the camera's mount recovered against the cell's truth, written as what [camera] calibration reads."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.board import Board, board_image
from vs_lines.cell.errors import CellError
from vs_lines.cli import main
from vs_lines.config.scenario import load_scenario
from vs_lines.geometry.camera import intrinsics, project
from vs_lines.geometry.se3 import inverse, transform_points
from vs_lines.model.arm import READY_Q
from vs_lines.studies.calibrate import MAX_TILT_DEG, calibration_views
from vs_lines.vision.calibration_file import read_calibration
from vs_lines.vision.chessboard import find_corners

#: A camera unlike the nominal one, on a mount the robot is not told: fx ≠ fy, principal point 15 px off the
#: centre, a barrel lens, the camera 2.5 cm off the flange's axis and turned 7.5°.
ODD = """
[camera]
fx = 530.0
fy = 500.0
cx = 304.5
cy = 254.5
distortion = [-0.2, 0.0, 0.0, 0.0, 0.0]
mount_translation = [0.015, -0.02, 0.05]
mount_rotation_vector = [0.05, -0.08, 0.1]
"""


def test_the_board_is_rendered_where_it_says():
    """Seen by the cell's camera, the detected corners are the board's corners projected: 0.08 px RMS, 0.2 px at
    most (the detector's own accuracy on a render)."""
    board = Board()
    config = vc.CellConfig(board=board)
    cell = vc.make_cell(config)
    K = vc.camera_intrinsics(cell)
    T_world_camera = calibration_views(board, K, 640, 480, 1)[0]
    vc.set_joint_positions(cell, vr.solve_ik(vr.load_robot(config.rig), T_world_camera, READY_Q))
    truth = project(K, transform_points(inverse(vc.camera_pose(cell)) @ board.T_world_board, board.corners()))
    renderer = vc.make_renderer(cell, profile="quality")  # multisampled in one render(): the bound is quality's
    try:
        corners = find_corners(renderer.render(), board.inner, truth + 3.0)  # a rough prediction orders them
    finally:
        renderer.close()
    assert corners is not None
    distances = np.linalg.norm(corners - truth, axis=1)
    assert np.sqrt(np.mean(distances**2)) < 0.08 and distances.max() < 0.2


def test_the_board_image_and_its_checks():
    image = board_image(Board(columns=5, rows=4, margin_squares=1.0), texels=10)
    assert image.shape == (60, 70, 3)
    assert image[0].min() == 255 and image[:, 0].min() == 255  # the white margin
    assert image[-15, 15, 0] == 0 and image[-15, 25, 0] == 255  # black at the board origin's square
    with pytest.raises(CellError, match="give it one more column"):
        Board(columns=6, rows=6)
    with pytest.raises(CellError, match="square_m"):
        Board(square_m=-0.01)


@pytest.mark.parametrize("fovy", [40.0, 60.0, 90.0])
def test_the_planned_views_look_at_the_board_from_every_side(fovy):
    """Whatever the lens, every planned view's optical axis hits the checkered area within its tilt bound,
    the views come from all around the board's normal, and they are turned about several axes (hand-eye)."""
    board = Board(position=np.array([0.2, -0.4, 0.3]), rotation_vector=np.array([0.3, 0.0, 0.5]))
    K = intrinsics(fovy, 640, 480)
    poses = calibration_views(board, K, 640, 480, 20)
    T_board = board.T_world_board
    width, height = board.columns * board.square_m, board.rows * board.square_m
    azimuths = []
    for T in poses:
        local = inverse(T_board) @ T
        axis, eye = local[:3, 2], local[:3, 3]
        assert math.degrees(math.acos(-axis[2])) <= MAX_TILT_DEG + 1e-9
        hit = eye - eye[2] / axis[2] * axis
        assert 0 < hit[0] < width and 0 < hit[1] < height
        corners = project(K, transform_points(inverse(local), board.corners()))
        assert np.all((corners > 0) & (corners < [640, 480]))  # the camera planned for sees it whole
        azimuths.append(math.atan2(eye[1] - hit[1], eye[0] - hit[0]))
    assert np.ptp(np.unwrap(np.sort(azimuths))) > math.radians(270)
    rotations = [poses[0][:3, :3].T @ T[:3, :3] for T in poses[1:]]
    axes = np.array([[R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]] for R in rotations])
    assert np.linalg.matrix_rank(axes, tol=1e-3) == 3


def test_calibrate_recovers_an_odd_camera_and_its_mount(tmp_path, capsys):
    """The workflow's target: focal lengths within 0.2 %, principal point within 1 px, hand-eye within 1 mm
    and 0.1°, from 15–30 views; the file it writes is what [camera] calibration reads."""
    scenario = tmp_path / "odd.toml"
    scenario.write_text(Path(load_scenario("translation").source).read_text() + ODD)  # its camera only
    out = tmp_path / "odd.yaml"
    assert main(["calibrate", "--out", str(out), "--scenario", str(scenario)]) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert 15 <= report["views"] <= 30
    assert report["fx_error_pct"] < 0.2 and report["fy_error_pct"] < 0.2
    assert report["principal_point_error_px"] < 1.0
    assert report["hand_eye_translation_error_mm"] < 1.0 and report["hand_eye_rotation_error_deg"] < 0.1
    assert abs(report["distortion"][0] - report["distortion_truth"][0]) < 0.01
    calibration = read_calibration(out)
    assert calibration.T_flange_camera is not None
    np.testing.assert_allclose(calibration.pinhole, (report["fx"], report["fy"], report["cx"], report["cy"]))
    np.testing.assert_allclose(calibration.T_flange_camera[:3, 3], [0.015, -0.02, 0.05], atol=1e-3)


def test_calibrate_refuses_bad_requests(tmp_path, capsys):
    assert main(["calibrate", "--out", str(tmp_path / "c.yaml"), "--views", "5"]) == 2
    assert "views = 5: must be 15 to 30" in capsys.readouterr().err
    assert main(["calibrate", "--out", str(tmp_path / "missing" / "c.yaml")]) == 2
    assert "does not exist; create it first" in capsys.readouterr().err
    assert not Path(tmp_path / "c.yaml").exists()
