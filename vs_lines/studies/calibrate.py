"""``vs-lines calibrate``: the camera's intrinsics, distortion and mount from images of a chessboard in the cell.

The workflow of a real cell, in the simulator: a board (:class:`vs_lines.cell.board.Board`) lies in the cell;
the arm shows it to the camera from ``views`` poses (:func:`calibration_views`) planned with what is known
before calibrating (the calibration it is told, else the [camera]'s nominal field of view; the mount the
robot is told); at each pose the camera takes a frame (its [imaging], the lens included), the vision finds
the board's corners and the robot reports its flange pose (Pinocchio's forward kinematics).
``cv2.calibrateCamera`` gives K and the distortion, ``cv2.calibrateHandEye`` T_flange_camera
(:mod:`vs_lines.vision.chessboard`). The result is compared with the cell's truth — the camera it renders,
its lens, its mount — for the report only.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, NamedTuple

import numpy as np

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.board import Board
from vs_lines.config.scenario import Scenario
from vs_lines.errors import CalibrationError
from vs_lines.geometry.calibration import CameraCalibration
from vs_lines.geometry.camera import intrinsics, project
from vs_lines.geometry.se3 import inverse, look_at, pose_error, so3_exp, transform_points
from vs_lines.geometry.vectors import Array
from vs_lines.loop.setups import cell_config, cell_loop
from vs_lines.plants.cell_camera import Camera
from vs_lines.settings import CALIBRATION_RENDER, Profile
from vs_lines.vision.chessboard import find_corners, fit_hand_eye, fit_intrinsics

#: Arm poses the board is shown from, by default (the workflow asks for 15–30).
VIEWS = 20
#: The fewest and the most views a calibration takes.
MIN_VIEWS, MAX_VIEWS = 15, 30
#: Largest angle between the optical axis and the board's normal [deg], and the roll about the optical axis.
MAX_TILT_DEG, MAX_ROLL_DEG = 40.0, 30.0
#: Share of the image's tighter side the checkered area fills, seen head-on.
FILL = 0.5
#: A view is moved back by 5 % at a time, up to this many times, until the board lies this far inside the image.
_BACK_OFF_STEPS, _BORDER = 30, 0.05
_GOLDEN = math.pi * (3.0 - math.sqrt(5.0))  # [rad] the golden angle: azimuths that never repeat


class CalibrationOutcome(NamedTuple):
    """The calibration, how many views it used of the arm poses it tried, its RMS reprojection error [px] and its errors
    against the cell's truth (:func:`truth_errors`)."""

    calibration: CameraCalibration
    views: int
    tried: int
    rms_px: float
    errors: dict[str, Any]


def calibration_views(board: Board, K: Array, width: int, height: int, count: int = VIEWS) -> list[Array]:
    """``count`` camera poses T_world_camera (4, 4) looking at ``board`` for a camera of intrinsics K (3, 3)
    [px] and a ``width`` × ``height`` image: on a spiral over the board (tilt up to ``MAX_TILT_DEG`` from its
    normal, golden-angle azimuths, rolls alternating up to ±``MAX_ROLL_DEG``), at 0.85–1.15 times the distance
    at which the board fills ``FILL`` of the image, aimed a quarter of the board off its centre in turn so that
    its corners reach every part of the image (where the distortion shows); a view that would not show the
    whole board 5 % inside the image is moved back along its line of sight until it does."""
    checkered = np.array([board.columns, board.rows]) * board.square_m
    distance = max(checkered[0] * K[0, 0] / (FILL * width), checkered[1] * K[1, 1] / (FILL * height))
    T_world_board = board.T_world_board
    poses = []
    for k in range(count):
        tilt = math.radians(MAX_TILT_DEG) * math.sqrt((k + 0.5) / count)
        azimuth = k * _GOLDEN
        roll = math.radians(MAX_ROLL_DEG) * ((k % 3) - 1) * (0.5 + 0.5 * ((k * 0.618) % 1.0))
        away = np.array([math.sin(tilt) * math.cos(azimuth), math.sin(tilt) * math.sin(azimuth), math.cos(tilt)])
        aim = board.centre + 0.25 * np.array([checkered[0] * math.cos(3 * azimuth),
                                              checkered[1] * math.sin(3 * azimuth), 0.0])
        range_m = distance * (0.85 + 0.3 * ((k * 0.382) % 1.0))
        for _ in range(_BACK_OFF_STEPS):  # a wide lens, seen from close and aslant, may cut the near side off
            T_board_camera = look_at(aim + range_m * away, -away, [0.0, 1.0, 0.0])
            T_board_camera[:3, :3] = T_board_camera[:3, :3] @ so3_exp(np.array([0.0, 0.0, roll]))
            if _whole(board, K, width, height, T_board_camera):
                break
            range_m *= 1.05
        poses.append(T_world_board @ T_board_camera)
    return poses


def _whole(board: Board, K: Array, width: int, height: int, T_board_camera: Array) -> bool:
    """Whether the board's corners project at least ``_BORDER`` of the image's size inside it."""
    pixels = project(K, transform_points(inverse(T_board_camera), board.corners()))
    low, high = _BORDER * np.array([width, height]), (1.0 - _BORDER) * np.array([width, height])
    return bool(np.all((pixels > low) & (pixels < high)))


def calibrate(scenario: Scenario, views: int = VIEWS, board: Board | None = None,
              profile: Profile = CALIBRATION_RENDER, seed: int = 0) -> CalibrationOutcome:
    """Calibrate the camera of ``scenario``'s cell (its [camera], [imaging] and mount) from ``views`` arm
    poses that show it ``board`` whole (default :class:`Board`), of up to 2 ``views`` planned
    (:func:`calibration_views`: what the robot cannot reach or the camera does not see whole is skipped);
    CalibrationError when fewer than ``MIN_VIEWS`` see it."""
    if not MIN_VIEWS <= views <= MAX_VIEWS:
        raise CalibrationError(f"views = {views}: must be {MIN_VIEWS} to {MAX_VIEWS} arm poses")
    board = board or Board()
    config = dataclasses.replace(cell_config(scenario), board=board)
    loop = cell_loop(scenario, render=profile, seed=seed)
    told = loop.calibration
    mount = (told.T_flange_camera if told is not None and told.T_flange_camera is not None
             else config.rig.default_mount())
    robot = vr.load_robot(dataclasses.replace(config.rig, T_flange_camera=mount))  # what the robot is told
    width, height = config.camera.width, config.camera.height
    K_known = told.K if told is not None else intrinsics(config.camera.fovy_deg, width, height)  # the data sheet's
    cell = vc.make_cell(config)
    camera = Camera(cell, profile, loop.imaging, loop.render_ahead)  # every frame follows a flush: a still
    try:
        flanges, found, tried = _show_board(cell, camera, robot, board, K_known, views)
    finally:
        camera.close()
    if len(found) < MIN_VIEWS:
        raise CalibrationError(f"the board was found whole from {len(found)} of {tried} arm poses ({views} wanted, "
                               f"at least {MIN_VIEWS}): move the board into the arm's reach and the camera's view")
    fit = fit_intrinsics(board.corners(), found, (width, height))
    T_flange_camera = fit_hand_eye(flanges, fit.T_camera_board)
    calibration = CameraCalibration(fit.K, fit.distortion, width, height, T_flange_camera)
    truth = CameraCalibration(config.camera.K, loop.imaging.distortion, width, height, config.rig.T_flange_camera)
    return CalibrationOutcome(calibration, len(found), tried, fit.rms_px, truth_errors(calibration, truth))


def _show_board(cell: vc.Cell, camera: Camera, robot: vr.RobotModel, board: Board, K: Array,
                views: int) -> tuple[list[Array], list[Array], int]:
    """Move the arm through up to 2 ``views`` planned poses (every other one first: a whole spiral, then those
    between) until ``views`` frames showed the whole board; returns, per such frame, the flange pose the robot
    reports (T_world_flange) and the corners found, and how many poses were tried."""
    candidates = calibration_views(board, K, cell.config.camera.width, cell.config.camera.height, 2 * views)
    mount = robot.rig.T_flange_camera
    flanges: list[Array] = []
    found: list[Array] = []
    q, tried = robot.rig.ready_q, 0
    for T_world_camera in candidates[::2] + candidates[1::2]:
        if len(found) == views:
            break
        tried += 1
        try:
            q = vr.solve_ik(robot, T_world_camera, q)
        except vr.UnreachableError:
            continue
        vc.set_joint_positions(cell, q)
        camera.flush()
        T_told = vr.camera_pose(robot, q)
        predicted = project(K, transform_points(inverse(T_told) @ board.T_world_board, board.corners()))
        corners = find_corners(camera.frame(), board.inner, predicted)
        if corners is not None:
            flanges.append(T_told @ inverse(mount))
            found.append(corners)
    return flanges, found, tried


def truth_errors(calibration: CameraCalibration, truth: CameraCalibration) -> dict[str, Any]:
    """A calibration against the truth: focal lengths [% of the truth's], principal point [px], distortion
    coefficients, and the mount's translation [mm] and rotation [deg]."""
    fx, fy, cx, cy = calibration.pinhole
    tx, ty, tcx, tcy = truth.pinhole
    errors: dict[str, Any] = {
        "fx_error_pct": 100.0 * abs(fx - tx) / tx, "fy_error_pct": 100.0 * abs(fy - ty) / ty,
        "principal_point_error_px": math.hypot(cx - tcx, cy - tcy),
        "distortion": list(calibration.distortion), "distortion_truth": list(truth.distortion),
    }
    if calibration.T_flange_camera is not None and truth.T_flange_camera is not None:
        translation, rotation = pose_error(calibration.T_flange_camera, truth.T_flange_camera)
        errors["hand_eye_translation_error_mm"] = 1e3 * float(translation)
        errors["hand_eye_rotation_error_deg"] = math.degrees(float(rotation))
    return errors
