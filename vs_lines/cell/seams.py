"""The trihedron's three seams as they really are (ground truth for the weld): straight part axes, or bent by the
plates' sag, and the torch's errors against them.

Part frame (``models/trihedron.xml``): seam k runs from the junction along the part axis e_k, between the two
plates that contain e_k; its bisector b_k = (Σ_{j≠k} e_j)/√2 points out of the corner into the octant.

The sag (``[part] seam_sag_mm``) bends the plates by the displacement field
D(p) = sag · Σ_k (max(p_k, 0)/L)² n_k, applied to every point p of the plates (L the plate size): zero at the
junction, smooth, it drops seam k by sag·(s/L)² along n_k at a distance s from the junction (the far end of each
seam sags by ``sag``). n_x = n_y = −z (the horizontal seams sag under gravity) and n_z = −(x + y)/√2 (the
vertical seam bows out of the corner): at the torch each sag is half lateral, half standoff.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vs_lines.geometry.se3 import inverse, transform_points
from vs_lines.geometry.vectors import Array

SEAM_NAMES = ("x", "y", "z")
#: (3, 3) the direction n_k each seam sags along, part frame.
SAG_DIRECTIONS = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, -1.0], [-1.0 / np.sqrt(2), -1.0 / np.sqrt(2), 0.0]])


def bisectors() -> Array:
    """(3, 3) the unit bisector b_k of each straight seam (rows), part frame."""
    return (np.ones((3, 3)) - np.eye(3)) / np.sqrt(2.0)


def sag_displacement(points: Array, sag_m: float, length_m: float) -> Array:
    """D(p) (..., 3) [m] of part-frame points (..., 3) [m] (see the module)."""
    share = (np.clip(np.asarray(points, dtype=float), 0.0, None) / length_m) ** 2  # (..., 3)
    return sag_m * share @ SAG_DIRECTIONS


def seam_points(k: int, s: Array, sag_m: float, length_m: float) -> tuple[Array, Array]:
    """Points c_k(s) (m, 3) and unit tangents (m, 3) of seam ``k`` at distances ``s`` (m,) [m] from the junction
    along e_k, part frame: c = s e_k + sag (s/L)² n_k, c' = e_k + 2 sag s/L² n_k."""
    s = np.asarray(s, dtype=float)[:, None]
    axis = np.eye(3)[k]
    points = s * axis + sag_m * (s / length_m) ** 2 * SAG_DIRECTIONS[k]
    tangents = axis + 2.0 * sag_m * s / length_m**2 * SAG_DIRECTIONS[k]
    return points, tangents / np.linalg.norm(tangents, axis=1, keepdims=True)


class SeamErrors(NamedTuple):
    """The torch against the true seam, one entry per sample (n,).

    Attributes:
        s: [m] the seam point the torch is on, from the junction.
        lateral, standoff: [m] the tip's offset from its taught place on the seam, along l = t × b and along
            b (positive: farther out of the corner).
        angle: [rad] between the torch axis and its taught direction there.
    """

    s: Array
    lateral: Array
    standoff: Array
    angle: Array


def seam_errors(T_world_part: Array, k: int, sag_m: float, length_m: float, tips_world: Array, axes_world: Array,
                ctwd_m: float, travel_angle_rad: float, travel_sign: float = 1.0) -> SeamErrors:
    """The errors of the torch tips (n, 3) with unit axes (n, 3) (world) on seam ``k`` of the part at
    ``T_world_part``: the taught tip is c(s) − d a*(s) with a* = −cos τ b + sin τ t (t the tangent, the way
    the torch travels: ``travel_sign`` = +1 away from the junction), d = ``ctwd_m``; s is where the offset of the
    tip from it is perpendicular to t (three Newton steps from the straight seam's answer)."""
    T_part_world = inverse(T_world_part)
    tips = transform_points(T_part_world, np.asarray(tips_world, dtype=float))
    axes = np.asarray(axes_world, dtype=float) @ T_part_world[:3, :3].T
    b0 = bisectors()[k]

    def at(s: Array) -> tuple[Array, Array, Array, Array]:
        points, tangents = seam_points(k, s, sag_m, length_m)
        t = travel_sign * tangents
        b = b0 - (tangents @ b0)[:, None] * tangents
        b /= np.linalg.norm(b, axis=1, keepdims=True)
        taught = -np.cos(travel_angle_rad) * b + np.sin(travel_angle_rad) * t
        return tips - (points - ctwd_m * taught), t, b, taught

    s = tips[:, k].copy()
    for _ in range(3):
        s = s + np.einsum("ij,ij->i", at(s)[0], travel_sign * at(s)[1])
    offset, t, b, taught = at(s)
    lateral_axis = np.cross(t, b)
    angle = np.arctan2(np.linalg.norm(np.cross(axes, taught), axis=1), np.einsum("ij,ij->i", axes, taught))
    return SeamErrors(s, np.einsum("ij,ij->i", offset, lateral_axis), np.einsum("ij,ij->i", offset, b), angle)


def seams_in_world(T_world_part: Array, k: int, s: Array, sag_m: float, length_m: float) -> Array:
    """Seam ``k``'s points at ``s`` (m,) in the world (m, 3) [m] (for the recording)."""
    return transform_points(T_world_part, seam_points(k, s, sag_m, length_m)[0])
