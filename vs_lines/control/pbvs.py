"""Baseline: position-based visual servoing from the pose estimated from the image of the trihedron.

The pose of the part in the camera frame is estimated from what the camera and a *calibrated* laser see: the
rotation from the three edge directions u̲_i (§4.4), the junction on its view line u̲_l, and its distance from
the laser spot triangulated with the known beam. The law (Chaumette & Hutchinson's PBVS on (c*t_c, θu)):
v = −λ c*R_cᵀ c*t_c, ω = −λ θu, a straight line of the camera centre.
"""

from __future__ import annotations

import numpy as np

from vs_lines.geometry.se3 import inverse, make_pose, so3_log
from vs_lines.geometry.vectors import Array, dot


def rotation_from_directions(u: Array) -> Array:
    """R_camera_part (..., 3, 3): the rotation closest (SVD) to the matrix whose columns are u̲_x, u̲_y, u̲_z,
    from the feature rows u (..., 3 lines, 3)."""
    U, _, Vt = np.linalg.svd(np.swapaxes(u, -1, -2))
    D = np.ones(u.shape[:-2] + (3,))
    D[..., 2] = np.sign(np.linalg.det(U @ Vt))
    return (U * D[..., None, :]) @ Vt


def triangulate(origin_a: Array, direction_a: Array, origin_b: Array, direction_b: Array) -> Array:
    """The midpoint (..., 3) of the closest approach of two rays (origins and unit directions, same frame)."""
    w = origin_a - origin_b
    b = dot(direction_a, direction_b)
    d, e = dot(direction_a, w), dot(direction_b, w)
    denominator = 1.0 - b**2
    s = (b * e - d) / denominator
    t = (e - b * d) / denominator
    return 0.5 * (origin_a + s[..., None] * direction_a + origin_b + t[..., None] * direction_b)


def junction_distance(R_camera_part: Array, junction_direction: Array, spot_camera: Array) -> Array:
    """Distance [m] from the optical centre to the junction, given a laser spot (..., 3) on one of the plates.

    Each plate is a plane through the junction with a part axis as normal; the spot's plate is the one whose
    quadrant contains it (its two other part coordinates ≥ 0)."""
    normals = np.swapaxes(R_camera_part, -1, -2)  # (..., 3 plates, 3): rows are the part axes, camera frame
    distance = dot(normals, spot_camera[..., None, :]) / dot(normals, junction_direction[..., None, :])
    junction = distance[..., None] * junction_direction[..., None, :]  # (..., 3, 3)
    in_part = np.einsum("...ji,...kj->...ki", R_camera_part, spot_camera[..., None, :] - junction)  # per plate
    off_face = np.minimum(in_part, 0.0) ** 2 * (1.0 - np.eye(3))  # negative in-plane coordinates only
    violation = off_face.sum(-1)
    best = np.argmin(np.where(distance > 0, violation, np.inf), axis=-1)
    return np.take_along_axis(distance, best[..., None], -1)[..., 0]


def estimate_pose(u: Array, junction_direction: Array, spot_ray: Array, laser_origin: Array,
                  laser_direction: Array) -> Array:
    """T_camera_part (..., 4, 4) from the edge directions, the junction's view line and the laser spot's
    camera ray (unit, camera frame), with the laser beam (origin [m], unit direction) known in the camera frame."""
    R = rotation_from_directions(u)
    spot = triangulate(np.zeros_like(spot_ray), spot_ray, laser_origin, laser_direction)
    distance = junction_distance(R, junction_direction, spot)
    return make_pose(R, distance[..., None] * junction_direction)


def pbvs_control(T_camera_part: Array, T_camera_part_star: Array, gain: float | Array) -> Array:
    """The camera screw (..., 6): v = −λ c*R_cᵀ c*t_c, ω = −λ θu, with T_c*c = T_c*p T_pc."""
    T = T_camera_part_star @ inverse(T_camera_part)  # current camera in the desired camera frame
    theta_u = so3_log(T[..., :3, :3])
    v = -(np.swapaxes(T[..., :3, :3], -1, -2) @ T[..., :3, 3:4])[..., 0]
    return np.asarray(gain)[..., None] * np.concatenate([v, -theta_u], axis=-1)
