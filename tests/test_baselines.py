"""Baselines: point IBVS's interaction matrix against a real camera motion, PBVS's pose estimate from the
trihedron and a calibrated laser, and one-step error decrease of each law."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import octant_view

from vs_lines.control.pbvs import estimate_pose, pbvs_control, rotation_from_directions, triangulate
from vs_lines.control.point_ibvs import point_ibvs_control, point_interaction_matrix, stacked_point_interaction
from vs_lines.geometry import inverse, make_pose, pose_error, se3_exp, so3_exp, transform_points
from vs_lines.geometry.camera import view_line
from vs_lines.kinematic import IdealCamera, LaserPointer, observe, orthogonal_trihedron


def test_point_interaction_matrix_matches_camera_motion(rng):
    """L of a point (x, y, Z) equals the finite difference of its image under a real camera motion (500×)."""
    eps = 1e-6
    for _ in range(500):
        P, screw = rng.uniform([-1, -1, 0.3], [1, 1, 3]), rng.normal(size=6)
        seen = [transform_points(inverse(se3_exp(screw * sign * eps)), P) for sign in (1, -1)]
        numeric = (seen[0][:2] / seen[0][2] - seen[1][:2] / seen[1][2]) / (2 * eps)
        analytic = point_interaction_matrix(P[:2] / P[2], P[2]) @ screw
        assert np.linalg.norm(numeric - analytic) <= 1e-6 * max(np.linalg.norm(analytic), 1.0)


def test_rotation_from_directions_is_the_closest_rotation(rng):
    """From exact or perturbed edge directions (rows u_x, u_y, u_z), the estimate is a rotation, exact
    without noise."""
    R = so3_exp(rng.normal(size=3))
    assert np.allclose(rotation_from_directions(R.T), R)
    noisy = rotation_from_directions(R.T + 1e-3 * rng.normal(size=(3, 3)))
    assert np.allclose(noisy.T @ noisy, np.eye(3)) and np.linalg.det(noisy) == pytest.approx(1.0)


def test_triangulation_of_intersecting_rays():
    """Two rays through a common point meet there."""
    point = np.array([0.1, -0.2, 0.7])
    origin_b = np.array([0.05, 0.0, 0.0])
    b = (point - origin_b) / np.linalg.norm(point - origin_b)
    assert np.allclose(triangulate(np.zeros(3), point / np.linalg.norm(point), origin_b, b), point)


def test_pose_estimate_from_the_trihedron_and_a_calibrated_laser(rng):
    """With exact features, the estimated T_camera_part is the true one (rotation, junction, its distance)."""
    lines, camera, laser = orthogonal_trihedron(), IdealCamera(unbounded=True), LaserPointer()
    checked = 0
    for _ in range(100):
        T = octant_view(rng, margin=0.15)
        obs = observe(T, lines, camera, laser, None)
        if not np.all(np.isfinite(obs.spot_px)):
            continue
        estimate = estimate_pose(obs.features.u, obs.features.junction, view_line(np.linalg.inv(camera.K), obs.spot_px),
                                 laser.origin, laser.direction)
        translation, rotation = pose_error(estimate, inverse(T))
        assert translation < 1e-9 and rotation < 1e-9
        checked += 1
    assert checked > 50


def test_baseline_laws_reduce_their_errors_in_one_step(rng):
    """Point IBVS (L at the current features) and PBVS: a short step along the law reduces the error."""
    lines = orthogonal_trihedron()
    corners = np.vstack([np.zeros(3), lines.ends])
    for _ in range(50):
        T_star = octant_view(rng)
        T = T_star @ make_pose(so3_exp(rng.normal(scale=0.2, size=3)), rng.normal(scale=0.05, size=3))
        def points(pose):
            P = transform_points(inverse(pose), corners)
            return P[:, :2] / P[:, 2:], P[:, 2]
        xy, depth = points(T)
        xy_star, _ = points(T_star)
        screw = point_ibvs_control(xy, xy_star, stacked_point_interaction(xy, depth), 1.0)
        after, _ = points(T @ se3_exp(screw * 1e-3))
        assert np.linalg.norm(after - xy_star) < np.linalg.norm(xy - xy_star)
        screw = pbvs_control(inverse(T), inverse(T_star), 1.0)
        moved = T @ se3_exp(screw * 1e-3)
        assert pose_error(moved, T_star)[0] < pose_error(T, T_star)[0]
