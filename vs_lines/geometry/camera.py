"""Pinhole camera: intrinsics, projection and pixel / normalized coordinates.

Image coordinates are pixels with the origin at the centre of the top-left pixel, x right, y down. The camera
frame is x right, y down, z forward [m].
"""

from __future__ import annotations

import math

import numpy as np

from vs_lines.errors import GeometryError
from vs_lines.geometry.vectors import Array, normalize


def intrinsics(fovy_deg: float, width: int, height: int) -> Array:
    """K (3, 3) of a square-pixel camera with vertical field of view ``fovy_deg`` [deg].

    The principal point is at ((W − 1)/2, (H − 1)/2), as MuJoCo's renderer places it, and
    f = (H / 2) / tan(fovy / 2) [px].
    """
    if not (isinstance(width, int) and isinstance(height, int)) or width < 1 or height < 1:
        raise GeometryError(f"width and height must be positive integers [px], got {width}×{height}")
    if not math.isfinite(fovy_deg) or not 0.0 < fovy_deg < 180.0:
        raise GeometryError(f"fovy must be in (0, 180) degrees, got {fovy_deg}")
    half = math.tan(math.radians(fovy_deg) / 2.0)
    if half <= 0.0 or not math.isfinite(0.5 * height / half):  # fovy so small its tangent rounds to 0
        raise GeometryError(f"fovy must be in (0, 180) degrees and give a finite focal length, got {fovy_deg}")
    focal = 0.5 * height / half
    return np.array([[focal, 0.0, (width - 1) / 2.0], [0.0, focal, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def camera_matrix(fovy_deg: float, width: int, height: int,
                  pinhole: tuple[float, float, float, float] | None = None) -> Array:
    """K (3, 3) [px]: from ``pinhole`` = (fx, fy, cx, cy) [px] when given (a calibrated camera: non-square pixels,
    an off-centre principal point), else :func:`intrinsics` of the field of view."""
    if pinhole is None:
        return intrinsics(fovy_deg, width, height)
    values = np.asarray(pinhole, dtype=float)
    if values.shape != (4,) or not np.all(np.isfinite(values)) or values[0] <= 0 or values[1] <= 0:
        raise GeometryError(f"fx, fy, cx, cy = {pinhole!r}: need 4 finite numbers with fx, fy > 0 [px]")
    fx, fy, cx, cy = values
    if not (-0.5 <= cx <= width - 0.5 and -0.5 <= cy <= height - 0.5):
        raise GeometryError(f"principal point ({cx}, {cy}) px lies outside the {width}×{height} image")
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


def project(K: Array, points_camera: Array) -> Array:
    """Pixels (..., 2) of camera-frame points (..., 3) [m]; points must have z > 0 to be meaningful."""
    homogeneous = points_camera @ K.T
    return homogeneous[..., :2] / homogeneous[..., 2:3]


def view_line(K_inv: Array, pixel: Array) -> Array:
    """Unit view-line directions K⁻¹(x, y, 1) / ‖·‖ (..., 3) of pixels (..., 2) [px], given K⁻¹ (3, 3)."""
    return normalize(pixel @ K_inv[:, :2].T + K_inv[:, 2])


def in_image(pixels: Array, width: int, height: int) -> Array:
    """True where pixel coordinates (..., 2) fall on the sensor (pixel centres span [0, W−1] × [0, H−1])."""
    x, y = pixels[..., 0], pixels[..., 1]
    return (x >= -0.5) & (x <= width - 0.5) & (y >= -0.5) & (y <= height - 0.5)


def project_segments(K: Array, starts_camera: Array, ends_camera: Array, near: float = 1e-3) -> Array:
    """Pixels (..., 2, 2) of 3D segments (..., 3) → (..., 3), clipped to the part in front of the camera
    (z ≥ ``near`` [m]); segments entirely behind it are NaN."""
    z0, z1 = starts_camera[..., 2:3], ends_camera[..., 2:3]
    with np.errstate(invalid="ignore", divide="ignore"):
        cut = np.clip((near - z0) / (z1 - z0), 0.0, 1.0)  # where the segment crosses z = near
    crossing = starts_camera + cut * (ends_camera - starts_camera)
    start = np.where(z0 >= near, starts_camera, crossing)
    end = np.where(z1 >= near, ends_camera, crossing)
    visible = (z0 >= near) | (z1 >= near)
    with np.errstate(invalid="ignore", divide="ignore"):
        pixels = np.stack([project(K, start), project(K, end)], axis=-2)
    return np.where(visible[..., None], pixels, np.nan)
