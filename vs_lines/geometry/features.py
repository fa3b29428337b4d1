"""The feature type both simulators (kinematic and MuJoCo) hand to the controller, and its errors.

All vectors in the camera frame (x right, y down, z forward). Leading dimensions (...) are independent runs,
so one value can hold a whole batch.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vs_lines.errors import GeometryError
from vs_lines.geometry.vectors import Array, norm


@dataclass(frozen=True)
class LineFeatures:
    """What the camera (and the laser) measure of n lines, as the control laws consume it.

    Lines that could not be measured are NaN; :meth:`lines_finite` tells which runs are complete.

    Attributes:
        h: (..., n, 3) unit normals h̲_i of the interpretation planes, the image lines (eq 16).
        u: (..., n, 3) unit 3D directions u̲_i (§4.4 recovers them from one image of the trihedron).
        junction: (..., 3) unit direction u̲_l of the view line through the junction (§4.2, §4.4);
            NaN where the lines have no common point.
        laser: (...) laser coordinate s [px] along its learned image line (§4.2, Remark 3); NaN where the
            spot is not seen.
    """

    h: Array
    u: Array
    junction: Array
    laser: Array

    def __post_init__(self) -> None:
        h, u = np.asarray(self.h, dtype=float), np.asarray(self.u, dtype=float)
        if h.ndim < 2 or h.shape[-1] != 3 or u.shape != h.shape:
            raise GeometryError(f"h and u must both have shape (..., n, 3), got {h.shape} and {u.shape}")
        junction, laser = np.asarray(self.junction, dtype=float), np.asarray(self.laser, dtype=float)
        if junction.shape != h.shape[:-2] + (3,):  # broadcasting is costly: only when needed
            junction = np.broadcast_to(junction, h.shape[:-2] + (3,))
        if laser.shape != h.shape[:-2]:
            laser = np.broadcast_to(laser, h.shape[:-2])
        for name, value in (("h", h), ("u", u), ("junction", junction), ("laser", laser)):
            object.__setattr__(self, name, value)

    @property
    def n_lines(self) -> int:
        """The number of lines n."""
        return int(self.h.shape[-2])

    def lines_finite(self) -> Array:
        """(...) True where every h̲_i and u̲_i is finite (a simulator or tracker marks lost lines with NaN)."""
        return np.asarray(np.isfinite(self.h).all((-1, -2)) & np.isfinite(self.u).all((-1, -2)))


class FeatureErrors(NamedTuple):
    """The errors the paper plots (Figures 9, 12, 17, 19, 22) and its Lyapunov functions (proofs A.1-A.3)."""

    orientation: Array  #: Σ‖u̲_i − u̲_i*‖
    image: Array  #: Σ‖h̲_i − h̲_i*‖
    laser_px: Array  #: |s − s*| [px], NaN where the spot is not seen
    lyapunov_u: Array  #: L_u = ½ Σ‖u̲_i − u̲_i*‖² (A.1)
    lyapunov_h: Array  #: L_h = ½ Σ‖h̲_i − h̲_i*‖² (eq 64)


def turned_features(features: LineFeatures, R_old_new: Array) -> LineFeatures:
    """The features after the camera turns about its optical centre by R_old_new (..., 3, 3) (the new camera's
    axes in the old frame): every camera-frame direction x becomes Rᵀx, depths do not change (eqs 20–21 with
    v = 0, integrated exactly), so no depth is needed; s is NaN (the spot moves with the beam)."""
    R = np.asarray(R_old_new, dtype=float)
    return LineFeatures(h=features.h @ R, u=features.u @ R,
                        junction=(features.junction[..., None, :] @ R)[..., 0, :],
                        laser=np.full(R.shape[:-2], np.nan))


def feature_errors(current: LineFeatures, desired: LineFeatures) -> FeatureErrors:
    """The errors of ``current`` against ``desired`` features, over leading dimensions."""
    du = norm(current.u - desired.u)
    dh = norm(current.h - desired.h)
    return FeatureErrors(
        orientation=du.sum(-1),
        image=dh.sum(-1),
        laser_px=np.abs(np.subtract(current.laser, desired.laser)),
        lyapunov_u=0.5 * (du**2).sum(-1),
        lyapunov_h=0.5 * (dh**2).sum(-1),
    )
