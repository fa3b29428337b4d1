"""From the tracked pixel lines, junction and spot to the controller's :class:`LineFeatures` (eq 16, §4.4)."""

from __future__ import annotations

import numpy as np

from vs_lines.geometry import LaserLine, LineFeatures, normal_from_pixel_line
from vs_lines.geometry.camera import view_line
from vs_lines.geometry.orientation import INSIDE_OCTANT, edge_orientations
from vs_lines.geometry.vectors import Array


def oriented_normals(lines_px: Array, K: Array) -> Array:
    """Unit normals h̲_i (3, 3) of pixel lines l_i (3, 3) whose direction (−b, a) points outward from the
    junction, oriented as eq (55), h̲_i ∝ u̲_l × u̲_i.

    For pixels p and p + t(−b, a) (t > 0) of the line, p̃ × (p̃ + t d̃) = −t l, and the view lines K⁻¹p̃ give
    K⁻¹p̃₁ × K⁻¹p̃₂ = det(K⁻¹) Kᵀ(p̃₁ × p̃₂) with det(K⁻¹) > 0, hence h̲ = −Kᵀl / ‖Kᵀl‖.
    """
    return -normal_from_pixel_line(lines_px, K)


def line_features(lines_px: Array, junction_px: Array, spot_px: Array, K: Array, laser_line: LaserLine | None,
                  epsilon: float = INSIDE_OCTANT, K_inv: Array | None = None) -> LineFeatures:
    """LineFeatures (n = 3) of the tracked pixel lines (3, 3) (ordered x, y, z, oriented outward), the junction
    (2,) and the spot (2,) [px, NaN when unseen]; s is NaN until a laser line is learned."""
    K_inv = np.linalg.inv(K) if K_inv is None else K_inv
    h = oriented_normals(lines_px, K)
    junction = view_line(K_inv, junction_px)
    u = edge_orientations(h, junction, epsilon)
    laser = np.array(np.nan if laser_line is None else float(laser_line.coordinate(spot_px)))
    return LineFeatures(h=h, u=u, junction=junction, laser=laser)
