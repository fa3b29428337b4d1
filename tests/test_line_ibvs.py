"""Baseline (ρ, θ) line IBVS: its interaction matrix against a real camera motion, the angle wrap, and the
known rank deficiency on three concurrent lines."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_line
from helpers import octant_view
from test_motion import line_seen_after

from vs_lines.control.line_ibvs import (
    line_ibvs_control,
    line_interaction_matrix,
    stacked_interaction,
    supporting_plane,
    wrap_angle,
)
from vs_lines.geometry import make_pose, rho_theta, so3_exp
from vs_lines.kinematic import IdealCamera, LaserPointer, observe, orthogonal_trihedron
from vs_lines.loop.setups import kinematic_setup


def test_rho_theta_interaction_matrix_matches_camera_motion(rng):
    """L of (ρ, θ) equals the finite difference of (ρ, θ) of a static line under a real camera motion (500×)."""
    eps = 1e-6
    for _ in range(500):
        line, screw = random_line(rng), rng.normal(size=6)
        rho, theta = rho_theta(line.h)
        if np.hypot(*line.h[:2]) < 0.05:
            continue  # the image line is nearly at infinity: (ρ, θ) is ill-conditioned there
        L = line_interaction_matrix(rho, theta, supporting_plane(line.u, line.h, line.depth))
        ahead = rho_theta(line_seen_after(line, screw, eps).h)
        behind = rho_theta(line_seen_after(line, screw, -eps).h)
        numeric = np.array([ahead[0] - behind[0], wrap_angle(ahead[1] - behind[1])]) / (2 * eps)
        assert np.linalg.norm(numeric - L @ screw) <= 1e-6 * max(np.linalg.norm(L @ screw), 1.0)


def test_any_plane_through_the_line_gives_the_same_matrix(rng):
    """The interaction matrix depends on the 3D line only, not on which plane through it is used."""
    line = random_line(rng)
    rho, theta = rho_theta(line.h)
    other_normal = np.cross(line.u, rng.normal(size=3))
    other = np.r_[other_normal, -other_normal @ line.closest_point()]
    assert np.allclose(line_interaction_matrix(rho, theta, supporting_plane(line.u, line.h, line.depth)),
                       line_interaction_matrix(rho, theta, other))


def test_theta_error_is_wrapped():
    """θ errors are wrapped to (−π, π], so a line at θ = π − 0.1 against θ* = −π + 0.1 turns by 0.2 only."""
    assert np.allclose(wrap_angle(np.array([2 * np.pi - 0.2, -2 * np.pi + 0.2, np.pi, -np.pi])),
                       [-0.2, 0.2, np.pi, np.pi])


def test_three_concurrent_lines_give_rank_five_and_miss_the_depth(rng):
    """With three concurrent lines, L (6×6) has rank 5; its null space is translation along the junction's
    line of sight, so that depth is never corrected: the law's v has no component along it."""
    lines, camera, laser = orthogonal_trihedron(), IdealCamera(unbounded=True), LaserPointer()
    for _ in range(50):
        T_star = octant_view(rng)
        obs = observe(T_star, lines, camera, laser, None)
        plane = supporting_plane(obs.features.u, obs.features.h, obs.depth)
        L = stacked_interaction(obs.features.h, plane)
        singular = np.linalg.svd(L, compute_uv=False)
        assert singular[4] > 1e-6 * singular[0] and singular[5] < 1e-10 * singular[0]
        along_sight = np.r_[obs.features.junction, 0, 0, 0]
        assert np.linalg.norm(L @ along_sight) < 1e-10
        moved = T_star @ make_pose(so3_exp(rng.normal(scale=0.1, size=3)), rng.normal(scale=0.05, size=3))
        h = observe(moved, lines, camera, laser, None).features.h
        screw = line_ibvs_control(h, obs.features.h, L, 1.0)
        assert abs(screw[:3] @ obs.features.junction) < 1e-9


def test_laser_row_matches_motion_along_the_junction_view_line_and_leaves_out_the_rest():
    """d s/dt = L_s v for the camera moving along u̲_l at the taught pose (finite difference of the learned s);
    the row is zero for ω and for v ⟂ u̲_l, where the real spot does move: what eq (53) leaves to the lines."""
    from vs_lines.config.scenario import load_scenario
    from vs_lines.control.line_ibvs import laser_interaction
    from vs_lines.plants.kinematic_run import teach_with_floor

    scenario = load_scenario("complex")
    setup = kinematic_setup(scenario)
    T = scenario.desired_pose()
    taught = teach_with_floor(setup, T).teaching
    u_l = taught.desired.junction[0]
    L_s = laser_interaction(u_l, taught.k)[0]

    def rate(screw):
        s = [float(observe(T @ make_pose(so3_exp(screw[3:] * dt), screw[:3] * dt), setup.lines, setup.camera,
                           setup.laser, taught.laser_line).features.laser) for dt in (1e-6, -1e-6)]
        return (s[0] - s[1]) / 2e-6

    along = np.concatenate([0.3 * u_l, np.zeros(3)])
    assert rate(along) == pytest.approx(float(L_s @ along), rel=2e-3)  # k: the slope fitted over ±1 cm
    sideways = np.concatenate([np.cross(u_l, [1.0, 0.0, 0.0]), np.zeros(3)])
    turning = np.array([0.0, 0.0, 0.0, 0.0, 1.0, 0.0])
    assert L_s @ sideways == pytest.approx(0.0, abs=1e-12) and np.all(L_s[3:] == 0)
    assert abs(rate(sideways)) > 1.0 and abs(rate(turning)) > 1.0


def test_line_ibvs_with_the_laser_converges_in_full_pose():
    """The seventh feature closes the depth that three concurrent lines leave free."""
    from vs_lines.config.scenario import load_scenario
    from vs_lines.plants.kinematic_run import simulate

    for name in ("complex", "translation"):
        scenario = load_scenario(name)
        setup = kinematic_setup(scenario, controller="line-ibvs-laser")
        result = simulate(setup, scenario.desired_pose(), scenario.initial_pose(), keep_history=False)
        assert result.status[0] == "converged" and result.translation_error_m[0] < 1e-6
