"""Calibration from images of a chessboard, with OpenCV: corner detection (``cv2.findChessboardCornersSB``),
intrinsics and distortion (``cv2.calibrateCamera``, Zhang's method refined over all views) and the camera's
pose on the flange (``cv2.calibrateHandEye``, Park and Martin's method, from the flange poses the robot reports
and the board poses the intrinsic calibration found).

Poses are 4×4 (``T_ab`` maps b to a) [m]; pixels as everywhere in vs-lines (origin at the top-left pixel's
centre, OpenCV's convention).
"""

from __future__ import annotations

from typing import NamedTuple

import cv2
import numpy as np

from vs_lines.errors import CalibrationError
from vs_lines.geometry.se3 import make_pose
from vs_lines.geometry.vectors import Array


class IntrinsicFit(NamedTuple):
    """What ``cv2.calibrateCamera`` found: K (3, 3) [px], (k1, k2, p1, p2, k3), the RMS reprojection error
    [px] and, per view, T_camera_board (4, 4)."""

    K: Array
    distortion: tuple[float, ...]
    rms_px: float
    T_camera_board: list[Array]


def find_corners(image: np.ndarray, inner: tuple[int, int], predicted: Array) -> Array | None:
    """The board's inner corners (N, 2) [px] in ``image`` (H, W, 3), in the order of ``predicted`` (N, 2) [px]
    (where the corners should be, roughly): a chessboard's grid can be read from any of its four outer corners,
    the order is the one nearest the prediction. None when the board is not found whole."""
    gray = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    found, corners = cv2.findChessboardCornersSB(gray, inner, flags=cv2.CALIB_CB_ACCURACY)
    if not found or corners is None:
        return None
    grid = corners.reshape(inner[1], inner[0], 2).astype(float)
    orders = [grid, grid[::-1], grid[:, ::-1], grid[::-1, ::-1]]
    return min((order.reshape(-1, 2) for order in orders),
               key=lambda points: float(np.linalg.norm(points - predicted, axis=1).sum()))


def fit_intrinsics(board_points: Array, views: list[Array], size: tuple[int, int]) -> IntrinsicFit:
    """Intrinsics and distortion from ``views`` (each (N, 2) [px]) of the board's ``board_points`` (N, 3) [m]
    in images of ``size`` = (width, height) [px]."""
    if len(views) < 3:
        raise CalibrationError(f"the board was found in {len(views)} views; intrinsic calibration needs at least 3")
    objects = [np.asarray(board_points, np.float32)] * len(views)
    images = [np.asarray(view, np.float32).reshape(-1, 1, 2) for view in views]
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-12)
    rms, K, distortion, rvecs, tvecs = cv2.calibrateCamera(objects, images, size, None, None, criteria=criteria)
    poses = [make_pose(cv2.Rodrigues(r)[0], np.ravel(t)) for r, t in zip(rvecs, tvecs, strict=True)]
    return IntrinsicFit(K, tuple(np.ravel(distortion)[:5].tolist()), float(rms), poses)


def fit_hand_eye(T_base_flange: list[Array], T_camera_board: list[Array]) -> Array:
    """T_flange_camera (4, 4) from the flange's poses in the robot's base (or world) frame and the board's in
    the camera's, one pair per view (the board fixed in the world)."""
    if len(T_base_flange) < 3 or len(T_base_flange) != len(T_camera_board):
        raise CalibrationError(f"hand-eye calibration needs at least 3 pairs of poses, got {len(T_base_flange)} "
                               f"flange and {len(T_camera_board)} board poses")
    R, t = cv2.calibrateHandEye([T[:3, :3] for T in T_base_flange], [T[:3, 3] for T in T_base_flange],
                                [T[:3, :3] for T in T_camera_board], [T[:3, 3] for T in T_camera_board],
                                method=cv2.CALIB_HAND_EYE_PARK)
    return make_pose(R, np.ravel(t))
