"""Baseline: classical image-based visual servoing on points (Espiau, Chaumette & Rives 1992).

A point at depth Z [m] with normalized image coordinates (x, y) moves as (ẋ, ẏ) = L (v, ω) for the camera
screw; the law is v = −λ L⁺ (s − s*) (:func:`vs_lines.control.ibvs.ibvs_step`), with L at the current, the
desired or the mean features.
"""

from __future__ import annotations

import numpy as np

from vs_lines.control.ibvs import ibvs_step
from vs_lines.geometry.vectors import Array


def point_interaction_matrix(xy: Array, depth: Array) -> Array:
    """L (..., 2, 6) of normalized image points (..., 2) at depths Z (...) [m], for the camera screw (v, ω)."""
    x, y = xy[..., 0], xy[..., 1]
    inv_z = 1.0 / np.asarray(depth)
    zero = np.zeros_like(x)
    row_x = [-inv_z, zero, x * inv_z, x * y, -(1 + x**2), y]
    row_y = [zero, -inv_z, y * inv_z, 1 + y**2, -x * y, -x]
    return np.stack([np.stack(row_x, -1), np.stack(row_y, -1)], -2)


def stacked_point_interaction(xy: Array, depth: Array) -> Array:
    """The (..., 2m, 6) interaction matrix of m points (..., m, 2) at depths (..., m)."""
    L = point_interaction_matrix(xy, depth)
    return L.reshape(L.shape[:-3] + (-1, 6))


def point_ibvs_control(xy: Array, xy_star: Array, L: Array, gain: float | Array) -> Array:
    """v = −λ L⁺ (s − s*): the camera screw (..., 6) from m points (..., m, 2) and their (..., 2m, 6) L."""
    error = (xy - xy_star).reshape(xy.shape[:-2] + (-1,))
    return ibvs_step(L, error, gain)
