"""The laser spot's image line and its coordinate s (§4.2, Remark 3), learned without laser-camera calibration.

The laser beam is rigidly linked to the camera, so its spot always lies on one image line (an epipolar line of
the camera / laser stereo rig). Recording a few spots while moving gives that line; s is the spot's signed
coordinate along it [px].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vs_lines.errors import VsLinesError
from vs_lines.geometry.vectors import Array


def laser_beam(baseline_m: float, tilt_deg: float) -> tuple[Array, Array]:
    """The beam of a laser pointer mounted ``baseline_m`` [m] along the camera's +x axis and tilted by
    ``tilt_deg`` about the camera's y axis towards the optical axis: its origin and unit direction in the camera
    frame (crossing the optical axis at depth baseline / tan(tilt) for a positive tilt)."""
    tilt = np.radians(tilt_deg)
    return np.array([baseline_m, 0.0, 0.0]), np.array([-np.sin(tilt), 0.0, np.cos(tilt)])


@dataclass(frozen=True)
class LaserLine:
    """The learned image line of the laser spot: a point ``origin`` and a unit ``direction``, in pixels."""

    origin: Array
    direction: Array

    def coordinate(self, spot_px: Array) -> Array:
        """s = (p − origin)ᵀ direction [px] for spots p (..., 2); NaN spots give NaN."""
        return (np.asarray(spot_px, dtype=float) - self.origin) @ self.direction

    def residual(self, spot_px: Array) -> Array:
        """Signed distance [px] of spots (..., 2) from the line (0 for a rigidly linked laser)."""
        normal = np.array([-self.direction[1], self.direction[0]])
        return (np.asarray(spot_px, dtype=float) - self.origin) @ normal


def fit_laser_line(spots_px: Array, origin_px: Array | None = None, min_spread_px: float = 1.0) -> LaserLine:
    """Least-squares line through recorded spot positions (m, 2) [px] (total least squares, by SVD).

    The direction's sign is fixed so that s grows from the first recorded spot to the last. The origin (s = 0)
    is the projection of ``origin_px`` on the line (e.g. the spot at the taught pose), by default the first
    spot's.

    Raises:
        VsLinesError: fewer than two finite spots, or spots spread over less than ``min_spread_px``.
    """
    spots = np.asarray(spots_px, dtype=float)
    spots = spots[np.all(np.isfinite(spots), axis=-1)] if spots.ndim == 2 else spots
    if spots.ndim != 2 or spots.shape[0] < 2 or spots.shape[1] != 2:
        raise VsLinesError("learning the laser line needs at least two seen spots, shape (m, 2) [px]")
    centred = spots - spots.mean(axis=0)
    _, singular, vt = np.linalg.svd(centred, full_matrices=False)
    if singular[0] / np.sqrt(len(spots)) < min_spread_px / 4:
        raise VsLinesError(f"the recorded laser spots spread over less than {min_spread_px} px: move further "
                           "along the line of sight while learning the laser line")
    direction = vt[0]
    if (spots[-1] - spots[0]) @ direction < 0:
        direction = -direction
    centre = spots.mean(axis=0)
    anchor = spots[0] if origin_px is None else np.asarray(origin_px, dtype=float)
    return LaserLine(origin=centre + ((anchor - centre) @ direction) * direction, direction=direction)
