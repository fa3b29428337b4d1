"""What the baselines need beyond the image lines, estimated from one image of the trihedron and a
calibrated laser: the part's pose (the edges' directions from §4.4, the junction on its view line at the
distance the laser spot gives, :func:`vs_lines.control.pbvs.estimate_pose`), and from it the point features of
point IBVS (the junction and the ends of the edges) and the line depths of the (ρ, θ) interaction matrices.

Camera frame (x right, y down, z forward), metres; the part frame has the junction at its origin and the
edges along its axes.
"""

from __future__ import annotations

import numpy as np

from vs_lines.control.measurement import Measurement, unmeasured
from vs_lines.control.pbvs import estimate_pose
from vs_lines.geometry.camera import view_line
from vs_lines.geometry.features import LineFeatures
from vs_lines.geometry.vectors import Array, cross, norm


def trihedron_points(T_camera_part: Array, edge_length_m: float) -> tuple[Array, Array]:
    """The junction and the three edge ends (at ``edge_length_m`` along the part axes) seen from the camera:
    normalized image coordinates (..., 4, 2) and depths Z (..., 4) [m]."""
    R, t = T_camera_part[..., :3, :3], T_camera_part[..., :3, 3]
    ends = t[..., None, :] + edge_length_m * np.swapaxes(R, -1, -2)  # rows: junction + L·(part axis i)
    points = np.concatenate([t[..., None, :], ends], axis=-2)
    with np.errstate(invalid="ignore", divide="ignore"):
        return points[..., :2] / points[..., 2:3], points[..., 2]


def trihedron_line_depths(T_camera_part: Array) -> Array:
    """Depths h_i (..., 3) [m] of the three edge lines (Prop. 1): the distance from the optical centre to the
    line through the junction t along part axis i, ‖t × u_i‖."""
    R, t = T_camera_part[..., :3, :3], T_camera_part[..., :3, 3]
    return norm(cross(t[..., None, :], np.swapaxes(R, -1, -2)))


def vision_measurement(K: Array, features: LineFeatures, spot_px: Array, needs: frozenset[str],
                       laser: tuple[Array, Array], plate_size_m: float) -> Measurement:
    """A batch of one: one frame's features (h̲_i, u̲_i, junction, s) and, where ``needs`` asks, the baselines'
    estimates from them: the part's pose (§4.4's directions, the junction at the distance the spot at
    ``spot_px`` (2,) [px] gives on the ``laser`` beam (origin [m], unit direction, camera frame), with the
    vision's intrinsics K (3, 3) [px]), the junction and edge ends as points, the line depths."""
    batched = LineFeatures(features.h[None], features.u[None], features.junction[None],
                           np.asarray(features.laser)[None])
    extra = unmeasured(1, 3, 4)
    if needs:
        ray = view_line(np.linalg.inv(K), spot_px)
        T = estimate_pose(batched.u, batched.junction, ray[None], *laser)
        xy, depth = trihedron_points(T, plate_size_m)
        extra = {"points_xy": xy, "points_depth": depth, "line_depth": trihedron_line_depths(T), "T_camera_part": T}
    return Measurement(batched, np.asarray(spot_px, dtype=float)[None], **extra)
