"""Depth control from the laser spot: eqs (51)-(53), §4.2.

The laser pointer is rigidly linked to the camera, so its spot moves in the image on a fixed (epipolar) line;
s [px] is the spot's signed coordinate along it (learned, Remark 3). Prop. 4: for Ω = 0 and a translation
V = v u̲_l, ṡ = k v / z² with k constant; the laws below use k identified by a small known motion.
"""

from __future__ import annotations

import numpy as np

from vs_lines.errors import VsLinesError
from vs_lines.geometry.vectors import Array


def depth_control(s: Array, s_star: Array, u_l: Array, mu_l: float | Array, k: float | Array) -> Array:
    """Eq (53): V_l = −(μ_l / k)(s − s*) u̲_l, shape (..., 3); zero where the spot is not seen (s NaN).

    Args:
        s: (...) current laser coordinates [px].
        s_star: (...) desired laser coordinates [px].
        u_l: (..., 3) unit view line through the junction, camera frame (orthogonal to every h̲_i of the
            trihedron, so V_l lies in the null space of V_h, eq 54).
        mu_l: gain μ_l > 0 [1/s].
        k: the constant of eq (51) [px/m], as identified by :func:`identify_depth_gain`.
    """
    error = np.subtract(s, s_star)
    speed = np.where(np.isnan(error), 0.0, error * (-mu_l / k))  # NaN (spot not seen): depth control pauses
    return speed[..., None] * u_l


def ideal_depth_control(s: Array, s_star: Array, u_l: Array, lam: float, k: float, z: Array) -> Array:
    """Eq (52): v = −λ z² (s − s*) / k along u̲_l, exponential when the spot depth z [m] is known; (..., 3)."""
    return (-lam * np.asarray(z) ** 2 / k * (np.asarray(s) - s_star))[..., None] * u_l


def identify_depth_gain(displacements_m: Array, s_samples: Array) -> float:
    """k of eq (51), the slope ds/dx [px/m] of the laser coordinate against known displacements along u̲_l.

    Args:
        displacements_m: (m,) displacements x_j [m] of the scene relative to the camera along u̲_l, in the
            paper's sign (a camera step of +δ along u̲_l is x = −δ, see :mod:`vs_lines.geometry.screw`).
        s_samples: (m,) laser coordinates measured at those displacements [px].

    Raises:
        VsLinesError: fewer than two distinct displacements, or a laser that does not move (k ≈ 0).
    """
    x = np.asarray(displacements_m, dtype=float)
    s = np.asarray(s_samples, dtype=float)
    if x.shape != s.shape or x.ndim != 1 or np.ptp(x) <= 0 or not np.all(np.isfinite(s)):
        raise VsLinesError("identifying k (eq 51) needs at least two distinct displacements, each with a seen "
                           "laser spot")
    slope = float(np.polyfit(x, s, 1)[0])
    if abs(slope) < 1e-6:
        raise VsLinesError("the laser spot does not move with depth (k ≈ 0): the laser beam must not pass "
                           "through the optical centre's line of sight; change [laser] offset or direction")
    return slope
