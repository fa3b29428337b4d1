"""A camera's calibration as a plain value: intrinsics K, lens distortion, the image size it holds for and,
from a hand-eye calibration, the camera's pose on the flange.

K (3, 3) [px] has no skew (the vision's pixel model, :mod:`vs_lines.geometry.camera`); ``distortion`` is
OpenCV's five coefficients (k1, k2, p1, p2, k3) (:mod:`vs_lines.geometry.distortion`); ``T_flange_camera``
(4, 4) maps camera coordinates (x right, y down, z forward) to the flange frame [m].

Imports numpy only: the scenario, the cell's loop settings and the calibration workflow share it; reading and
writing the YAML files is :mod:`vs_lines.vision.calibration_file`'s (OpenCV's FileStorage).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vs_lines.errors import CalibrationError, VsLinesError
from vs_lines.geometry.camera import camera_matrix
from vs_lines.geometry.distortion import NO_DISTORTION
from vs_lines.geometry.line import check_rotation
from vs_lines.geometry.vectors import Array


@dataclass(frozen=True, eq=False)  # arrays: compared by identity
class CameraCalibration:
    """Intrinsics K (3, 3) [px], distortion (k1, k2, p1, p2, k3), a ``width`` × ``height`` image [px] and the
    camera's pose on the flange (4, 4) [m] (None: not calibrated). Invalid values raise
    :class:`~vs_lines.errors.CalibrationError` naming the field."""

    K: Array
    distortion: tuple[float, ...] = NO_DISTORTION
    width: int = 640
    height: int = 480
    T_flange_camera: Array | None = None

    def __post_init__(self) -> None:
        K = np.array(self.K, dtype=float)
        if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 1] != 0 or np.any(K[1:, 0] != 0) \
                or K[2, 1] != 0 or K[2, 2] != 1:
            raise _error("camera_matrix", f"must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] [px], got {K.tolist()}")
        try:
            camera_matrix(0.0, self.width, self.height, (K[0, 0], K[1, 1], K[0, 2], K[1, 2]))
        except VsLinesError as exc:
            raise _error("camera_matrix", str(exc)) from None
        distortion = np.array(self.distortion, dtype=float)
        if distortion.shape != (5,) or not np.all(np.isfinite(distortion)):
            raise _error("distortion_coefficients", f"must be 5 finite numbers (k1, k2, p1, p2, k3), got "
                         f"{distortion.tolist()}")
        K.setflags(write=False)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "distortion", tuple(distortion.tolist()))
        if self.T_flange_camera is not None:
            T = np.array(self.T_flange_camera, dtype=float)
            if T.shape != (4, 4) or not np.all(np.isfinite(T)) or not np.allclose(T[3], [0, 0, 0, 1]):
                raise _error("T_flange_camera", f"must be a 4×4 homogeneous transform, got shape {T.shape}")
            T[:3, :3] = _nearest_rotation(T[:3, :3])
            T.setflags(write=False)
            object.__setattr__(self, "T_flange_camera", T)

    @property
    def pinhole(self) -> tuple[float, float, float, float]:
        """(fx, fy, cx, cy) [px]."""
        return float(self.K[0, 0]), float(self.K[1, 1]), float(self.K[0, 2]), float(self.K[1, 2])


def _nearest_rotation(R: Array) -> Array:
    """The rotation nearest R (SVD) when R is one to 1e-4 (a file's rounded digits), else CalibrationError."""
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-4 or np.linalg.det(R) < 0:
        raise _error("T_flange_camera", "its upper-left 3×3 block must be a rotation matrix (RᵀR = I, det R = +1)")
    u, _, vt = np.linalg.svd(R)
    return check_rotation(u @ vt, "T_flange_camera rotation")


def _error(field: str, message: str) -> CalibrationError:
    exc = CalibrationError(f"{field} {message}")
    exc.field = field
    return exc
