"""Planar parallelogram faces and where a ray first meets them (the ideal laser's spot).

A face is (corner, edge a, edge b) [m]: the points corner + α a + β b with α, β ∈ [0, 1]. The edges need not
be orthogonal: α and β come from the dual basis of (a, b) in the face's plane.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vs_lines.geometry.vectors import Array, cross, dot, normalize


class FacePlanes(NamedTuple):
    """m faces, precomputed for :func:`first_hit` (all in one frame)."""

    normal: Array  #: (m, 3) unit normals a × b / ‖a × b‖
    offset: Array  #: (m,) nᵀ corner [m]
    dual: Array  #: (2m, 3) rows d_a, d_b with d_aᵀ a = 1, d_aᵀ b = 0 (and so on), face after face [1/m]
    dual_corner: Array  #: (2m,) dual @ corner


def face_planes(faces: Array) -> FacePlanes:
    """Precompute faces (m, 3, 3) = (corner, edge a, edge b) [m]; they must not be degenerate (a × b ≠ 0)."""
    faces = np.asarray(faces, dtype=float).reshape(-1, 3, 3)
    corner, edges = faces[:, 0], faces[:, 1:]  # (m, 3), (m, 2, 3)
    normal = normalize(cross(edges[:, 0], edges[:, 1]))
    gram = edges @ np.swapaxes(edges, -1, -2)  # (m, 2, 2)
    dual = np.linalg.solve(gram, edges)  # (m, 2, 3): (E Eᵀ)⁻¹ E, so that dual @ Eᵀ = I
    return FacePlanes(normal, dot(normal, corner), dual.reshape(-1, 3),
                      (dual @ corner[:, :, None]).reshape(-1))


def first_hit(origin: Array, direction: Array, planes: FacePlanes) -> Array:
    """Distance (...) along the ray origin + λ direction (each (..., 3), same frame as the faces) to the nearest
    face it meets at λ > 0; NaN where it meets none. λ is in units of ‖direction‖ (metres for a unit one)."""
    m = len(planes.offset)
    if m == 0:
        return np.full(np.shape(origin)[:-1], np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        distance = (planes.offset - origin @ planes.normal.T) / (direction @ planes.normal.T)  # (..., m)
        coords = origin @ planes.dual.T - planes.dual_corner + np.repeat(distance, 2, -1) * (direction @ planes.dual.T)
    coords = coords.reshape(coords.shape[:-1] + (m, 2))
    on_face = (distance > 1e-9) & ((coords >= 0.0) & (coords <= 1.0)).all(-1)
    best = np.where(on_face, distance, np.inf).min(-1)
    return np.where(np.isfinite(best), best, np.nan)
