"""The control laws as pure functions: depth control, activation schedules, weighting, batching, signs."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import moved_in_octant, octant_view

from vs_lines.control import (
    Activation,
    Gains,
    ScheduleConfig,
    activation_weights,
    alignment_error,
    depth_control,
    identify_depth_gain,
    image_error_vector,
    initial_schedule,
    plucker_law,
    unprojected_translation_control,
    update_schedule,
    weighted_translation_control,
)
from vs_lines.errors import ScenarioError, VsLinesError
from vs_lines.geometry import LineFeatures, feature_errors, se3_exp
from vs_lines.kinematic import IdealCamera, LaserPointer, observe, orthogonal_trihedron


def features_at(T, laser_line=None):
    return observe(T, orthogonal_trihedron(), IdealCamera(unbounded=True), LaserPointer(), laser_line)


def test_identify_depth_gain_recovers_a_slope():
    """k (eq 51) is the least-squares slope ds/dx of the recorded laser coordinates."""
    x = np.linspace(-0.01, 0.01, 5)
    assert identify_depth_gain(x, 3.0 - 250.0 * x) == pytest.approx(-250.0)
    with pytest.raises(VsLinesError, match="two distinct"):
        identify_depth_gain(np.zeros(3), np.arange(3.0))
    with pytest.raises(VsLinesError, match="does not move"):
        identify_depth_gain(x, np.ones(5))


def test_depth_control_drives_s_toward_s_star():
    """Eq (53): with ṡ = k v (Prop. 4 at the identification point), V_l gives ṡ = −μ_l (s − s*)."""
    u_l, k, mu_l = np.array([0.0, 0.0, 1.0]), -120.0, 0.7
    V_l = depth_control(np.float64(5.0), 1.0, u_l, mu_l, k)
    assert k * (V_l @ u_l) == pytest.approx(-mu_l * 4.0)


def test_depth_control_pauses_without_a_spot():
    """A NaN laser coordinate (spot not seen) gives V_l = 0, not NaN."""
    assert np.all(depth_control(np.array([np.nan, 2.0]), 0.0, np.eye(3)[:2], 1.0, 10.0)[0] == 0.0)


def test_sequential_schedule_switches_translation_on_at_t_omega():
    """Eq (40): V_h off until the orientation error drops below the threshold, then a unit step."""
    config = ScheduleConfig(Activation.SEQUENTIAL, translation_threshold=1e-3, depth_threshold=1e-4)
    state = initial_schedule(config, (2,))
    state = update_schedule(state, config, 1.0, np.array([1e-2, 1e-4]), np.array([0.5, 0.5]))
    w_h, w_l = activation_weights(state, config, 1.0)
    assert w_h.tolist() == [0.0, 1.0] and w_l.tolist() == [0.0, 0.0]
    state = update_schedule(state, config, 2.0, np.array([1e-2, 1e-5]), np.array([0.5, 1e-5]))
    assert activation_weights(state, config, 2.0)[1].tolist() == [0.0, 1.0]
    state = update_schedule(state, config, 3.0, np.array([1.0, 1.0]), np.array([1.0, 1.0]))
    assert activation_weights(state, config, 3.0)[0].tolist() == [0.0, 1.0]  # latched, never switched off


def test_simultaneous_schedule_translates_from_the_start():
    """Simultaneous: w_h = 1 at t = 0; depth still waits for the partial pose (§4.5)."""
    config = ScheduleConfig(Activation.SIMULTANEOUS)
    w_h, w_l = activation_weights(initial_schedule(config, (1,)), config, 0.0)
    assert w_h.tolist() == [1.0] and w_l.tolist() == [0.0]


def test_smooth_schedule_ramps_monotonically():
    """Smooth: the translation weight rises from 0 to 1 over ramp_time with zero slope at both ends."""
    config = ScheduleConfig(Activation.SMOOTH, ramp_time=2.0)
    state = update_schedule(initial_schedule(config, (1,)), config, 1.0, np.array([0.0]), np.array([1.0]))
    times = np.linspace(0.0, 4.0, 401)
    weights = np.array([activation_weights(state, config, t)[0][0] for t in times])
    assert weights[times <= 1.0].max() == 0.0 and weights[times >= 3.0].min() == 1.0
    assert np.all(np.diff(weights) >= 0)
    assert np.abs(np.diff(weights)).max() < 0.012  # C¹: no jump (a step would jump by 1)


def test_schedule_rejects_bad_configuration():
    """An unknown mode or a non-positive threshold raises ScenarioError listing the choices."""
    with pytest.raises(ScenarioError, match="sequential, simultaneous, smooth"):
        ScheduleConfig("cascade")
    with pytest.raises(ScenarioError, match="ramp_time"):
        ScheduleConfig(ramp_time=0.0)
    with pytest.raises(ScenarioError, match="mu_h"):
        Gains(mu_h=-1.0)


def test_weighting_matrices_generalise_scalar_weights(rng):
    """Eq (45): B_i = b_i I₃ as matrices equals scalar weights b_i; B_i = I₃ is eq (49)."""
    u, h, h_star = (rng.normal(size=(3, 3)) for _ in range(3))
    b = rng.uniform(0.5, 2.0, size=3)
    as_matrices = weighted_translation_control(u, h, h_star, 0.7, b[:, None, None] * np.eye(3))
    assert np.allclose(as_matrices, weighted_translation_control(u, h, h_star, 0.7, b))
    assert np.allclose(weighted_translation_control(u, h, h_star, 0.7, np.ones(3)),
                       weighted_translation_control(u, h, h_star, 0.7))


def test_single_line_projection_keeps_only_the_useful_component(rng):
    """Eq (39) projects eq (35) on h̲: −μ ε h̲ is the h̲-component of −μ e_h (e_h = u × (h − h*))."""
    for _ in range(50):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        h = np.cross(u, rng.normal(size=3))
        h /= np.linalg.norm(h)
        h_star = rng.normal(size=3)
        full = unprojected_translation_control(u[None], h[None], h_star[None], 1.0)
        eps = alignment_error(u, h, h_star)
        assert full @ h == pytest.approx(-eps)
        assert np.allclose(image_error_vector(u, h, h_star), np.cross(u, h - h_star))


def test_law_batches_like_a_loop(rng):
    """One batched evaluation over B runs equals B single evaluations."""
    T_star = octant_view(rng)
    poses = np.stack([moved_in_octant(rng, T_star) for _ in range(6)])
    desired = features_at(T_star).features
    batch = features_at(poses).features
    batch = LineFeatures(batch.h, batch.u, batch.junction, rng.normal(size=6))
    weights = (rng.uniform(size=6), rng.uniform(size=6))
    together = plucker_law(batch, desired, Gains(), -80.0, weights).screw
    for i in range(6):
        one = LineFeatures(batch.h[i], batch.u[i], batch.junction[i], batch.laser[i])
        alone = plucker_law(one, desired, Gains(), -80.0, (weights[0][i], weights[1][i])).screw
        assert np.allclose(together[i], alone, atol=1e-15)


def test_one_step_of_the_law_reduces_both_lyapunov_functions(rng):
    """Sign guard: a short camera motion along the law's screw decreases L_u and L_h (camera screw sign)."""
    for _ in range(100):
        T_star = octant_view(rng)
        T = moved_in_octant(rng, T_star) @ se3_exp(np.r_[0, 0, 0, rng.normal(scale=0.3, size=3)])
        desired, current = features_at(T_star).features, features_at(T).features
        screw = plucker_law(current, desired, Gains(), 1.0, (0.0, 0.0)).screw  # rotation only
        after = features_at(T @ se3_exp(screw * 1e-3)).features
        assert feature_errors(after, desired).lyapunov_u < feature_errors(current, desired).lyapunov_u
        T_rot = T_star.copy()
        T_rot[:3, 3] = T[:3, 3]  # orientation converged: the translation law alone
        current = features_at(T_rot).features
        screw = plucker_law(current, desired, Gains(), 1.0, (1.0, 0.0)).screw
        after = features_at(T_rot @ se3_exp(screw * 1e-3)).features
        assert feature_errors(after, desired).lyapunov_h < feature_errors(current, desired).lyapunov_h
