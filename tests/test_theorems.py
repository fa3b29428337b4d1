"""The paper's stability results, checked numerically: Theorem 1 (rotation, eq 43), Theorem 3 (trihedron
translation, eq 49), Proposition 2 (one line, eq 39) and the unstable stationary points."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import moved_in_octant, octant_view

from vs_lines.control import ScheduleConfig, rotation_control, trihedron_translation_control
from vs_lines.geometry import normal_rate, so3_exp
from vs_lines.geometry.se3 import look_at
from vs_lines.kinematic import IdealCamera, LineSet, observe, orthogonal_trihedron
from vs_lines.kinematic.sensors import LaserPointer
from vs_lines.plants.kinematic_run import KinematicSetup, simulate

MU = 1.0


def lyapunov(u: np.ndarray, u_star: np.ndarray) -> np.ndarray:
    return 0.5 * ((u - u_star) ** 2).sum((-1, -2))


def rotate_under_law(u: np.ndarray, u_star: np.ndarray, dt: float, steps: int) -> np.ndarray:
    """Integrate u̇ = Ω × u (eq 41) exactly per step under Ω of eq (43), batched over (..., n, 3);
    return L_u along the way, shape (steps + 1, ...)."""
    values = [lyapunov(u, u_star)]
    for _ in range(steps):
        Omega = rotation_control(u, u_star, MU)
        u = u @ np.swapaxes(so3_exp(Omega * dt), -1, -2)
        values.append(lyapunov(u, u_star))
    return np.array(values)


def test_theorem1_lyapunov_derivative_is_eq63(rng):
    """L̇_u = −μ_u ‖Σ u_i × u_i*‖² (eq 63) for random rigid line sets, against a finite difference."""
    for _ in range(200):
        n = rng.integers(1, 6)
        u_star = rng.normal(size=(n, 3))
        u_star /= np.linalg.norm(u_star, axis=1, keepdims=True)
        u = u_star @ so3_exp(rng.normal(size=3)).T
        Omega = rotation_control(u, u_star, MU)
        eps = 1e-6
        forward = lyapunov(u @ so3_exp(Omega * eps).T, u_star)
        backward = lyapunov(u @ so3_exp(-Omega * eps).T, u_star)
        sum_of_crosses = Omega / MU
        assert (forward - backward) / (2 * eps) == pytest.approx(-MU * float(sum_of_crosses @ sum_of_crosses),
                                                                 rel=1e-6, abs=1e-12)


def test_theorem1_lyapunov_strictly_decreases_to_zero(rng):
    """Under eq (43), L_u strictly decreases and u_i → u_i* for random rigid sets with u_i(0) ≠ −u_i*."""
    for n in range(1, 6):
        batch = 10
        u_star = rng.normal(size=(batch, n, 3))
        u_star /= np.linalg.norm(u_star, axis=-1, keepdims=True)
        axis = rng.normal(size=(batch, 3))
        angle = rng.uniform(0.1, np.pi - 0.1, size=(batch, 1))
        u = u_star @ np.swapaxes(so3_exp(axis / np.linalg.norm(axis, axis=1, keepdims=True) * angle), 1, 2)
        values = rotate_under_law(u, u_star, dt=0.05, steps=6000)
        active = values[:-1] > 1e-24
        assert np.all(np.diff(values, axis=0)[active] < 0)
        assert np.all(values[-1] < 1e-12)


def test_opposite_orientation_is_an_unstable_stationary_point():
    """u = −u* gives Ω = 0 (stationary), but a 1e-6 rad perturbation leaves it and converges to u*."""
    u_star = np.array([[0.0, 0.6, 0.8]])
    assert np.all(rotation_control(-u_star, u_star, MU) == 0.0)
    perturbed = -u_star @ so3_exp(np.array([1e-6, 0.0, 0.0])).T
    values = rotate_under_law(perturbed, u_star, dt=0.05, steps=1500)
    assert values[0] == pytest.approx(2.0, abs=1e-9)
    assert values[-1] < 1e-12


def test_theorem1_for_the_trihedron_every_half_turn_is_stationary_though_no_u_is_opposite(rng):
    """Where the paper is wrong: for three orthonormal u_i*, Σ u_i × R u_i* = vee(R − Rᵀ) = 2 sin θ a, so every
    rotation by π, about any axis, is stationary (L_u = 4, its maximum) while generically no u_i = −u_i*
    (Lemma 1 / Theorem 1 claim u_i = ±u_i* there). Below π the angle obeys θ̇ = −2 μ_u sin θ and converges."""
    u_star = np.eye(3)
    axes = rng.normal(size=(50, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    half_turns = u_star @ np.swapaxes(so3_exp(np.pi * axes), -1, -2)
    assert np.abs(rotation_control(half_turns, u_star, MU)).max() < 1e-14
    assert lyapunov(half_turns, u_star) == pytest.approx(np.full(50, 4.0), abs=1e-12)
    assert np.linalg.norm(half_turns + u_star, axis=-1).min(-1).min() > 0.01  # no edge reversed
    theta = rng.uniform(0.1, np.pi - 1e-3, size=(50, 1))
    turned = u_star @ np.swapaxes(so3_exp(theta * axes), -1, -2)
    Omega = rotation_control(turned, u_star, MU)
    np.testing.assert_allclose(Omega, -2 * MU * np.sin(theta) * axes, atol=1e-12)  # θ̇ = −2 μ_u sin θ
    values = rotate_under_law(turned[:5], u_star, dt=0.05, steps=3000)  # from just below π too
    assert np.all(np.diff(values, axis=0)[values[:-1] > 1e-24] < 0) and np.all(values[-1] < 1e-12)


def test_theorem3_lyapunov_derivative_is_negative_in_an_octant(rng):
    """With u = u*, eq (49) gives L̇_h = Σ (Vᵀh_j/h_j) ε_j < 0 (eq 67, 78) for random views inside one octant,
    and that matches a finite difference of L_h under the camera's motion."""
    lines, camera, laser = orthogonal_trihedron(), IdealCamera(unbounded=True), LaserPointer()
    for _ in range(500):
        T_star = octant_view(rng)
        T = moved_in_octant(rng, T_star)
        desired = observe(T_star, lines, camera, laser, None).features
        current = observe(T, lines, camera, laser, None)
        f = current.features
        V = trihedron_translation_control(f.u, f.h, desired.h, MU)
        h_dot = normal_rate(f.u, f.h, current.depth, V, np.zeros(3))
        L_dot = -float((h_dot * desired.h).sum())  # eq (65)
        eps = 1e-7
        values = []
        for sign in (1.0, -1.0):
            T_moved = T.copy()
            T_moved[:3, 3] += T[:3, :3] @ (-V) * sign * eps  # camera velocity v = −V (paper's sign)
            h = observe(T_moved, lines, camera, laser, None).features.h
            values.append(0.5 * float(((h - desired.h) ** 2).sum()))
        assert (values[0] - values[1]) / (2 * eps) == pytest.approx(L_dot, rel=1e-4, abs=1e-9)
        if np.abs(f.h - desired.h).max() > 1e-6:
            assert L_dot < 0


def _lyapunov_h_rate(T: np.ndarray, T_star: np.ndarray) -> float:
    """dL_h/dt under eq (49) by a central finite difference of the camera's motion (v = −V)."""
    lines, camera, laser = orthogonal_trihedron(), IdealCamera(unbounded=True), LaserPointer()
    desired = observe(T_star, lines, camera, laser, None).features
    f = observe(T, lines, camera, laser, None).features
    V = trihedron_translation_control(f.u, f.h, desired.h, MU)
    values = []
    for sign in (1.0, -1.0):
        moved = T.copy()
        moved[:3, 3] += T[:3, :3] @ (-V) * sign * 1e-7
        h = observe(moved, lines, camera, laser, None).features.h
        values.append(0.5 * float(((h - desired.h) ** 2).sum()))
    return (values[0] - values[1]) / 2e-7


def test_theorem3_fails_near_an_edge_line():
    """Where the paper is wrong: L̇_h > 0 inside the octant. Desired view from (0.988, 0.081, 0.004), next to
    the plate z = 0; camera, same orientation, at (0.026, 0.009, 0.778), 0.035 rad from the z edge: L̇_h ≈ +0.96.
    The loop does not start there: the x edge is behind that camera, and the run stops as lost at step 0."""
    eye = np.array([0.988, 0.081, 0.004])
    T_star = look_at(eye, -eye, np.array([0.0, 0.0, 1.0]))
    T = T_star.copy()
    T[:3, 3] = [0.026, 0.009, 0.778]
    assert _lyapunov_h_rate(T, T_star) == pytest.approx(0.96, abs=0.01)
    result = simulate(KinematicSetup(camera=IdealCamera(unbounded=True), laser=None, max_steps=100), T_star, T)
    assert result.status[0] == "lost_features" and result.steps[0] == 0 and "line 0" in result.message[0]


def test_theorem3_holds_near_the_faces_away_from_the_edges(rng):
    """The domain as it is: with the camera ≥ 0.1 rad (seen from the junction) from every edge line, L̇_h < 0,
    desired views right next to the plates included."""
    checked = 0
    while checked < 150:
        desired, current = rng.uniform(0, 1, 3), rng.uniform(0, 1, 3)
        desired[rng.integers(3)] *= rng.uniform(0, 0.05)  # next to a plate
        direction = np.sort(current / np.linalg.norm(current))
        if np.linalg.norm(direction[:2]) < 0.1:  # within 0.1 rad of an edge line
            continue
        T_star = look_at(desired, -desired, np.array([0.0, 0.0, 1.0]) + rng.normal(scale=0.3, size=3))
        T = T_star.copy()
        T[:3, 3] = current
        assert _lyapunov_h_rate(T, T_star) < 0
        checked += 1


def test_theorem3_closed_loop_converges_inside_the_octant(rng):
    """Orientation converged, eq (49) alone: L_h strictly decreases and h_i → h_i* (camera stays in the octant)."""
    setup = KinematicSetup(camera=IdealCamera(unbounded=True), laser=None, max_steps=3000)
    for _ in range(4):
        T_star = octant_view(rng, margin=0.2)
        initial = np.stack([moved_in_octant(rng, T_star, margin=0.2) for _ in range(8)])
        result = simulate(setup, T_star, initial)
        L_h = result.history.errors.lyapunov_h
        positions = result.history.T_part_camera[..., :3, 3]
        assert np.all(result.status == "converged")
        servoing = np.arange(len(L_h) - 1)[:, None] < result.steps  # steps before each run stopped
        assert np.all(np.diff(L_h, axis=0)[servoing] < 0)
        assert np.all(positions > 0)
        # u = u* to rounding (the taught reference is the mean of the teaching frames): no rotation at all
        assert np.abs(result.history.Omega).max() < 1e-15


def test_proposition2_single_line_converges(rng):
    """Eq (39) for one line, sequential: u → u* then h → h*, from random poses with u(0) ≠ −u*."""
    line = LineSet(starts=np.array([[0.0, 0.0, 0.0]]), ends=np.array([[0.3, 0.0, 0.0]]))
    setup = KinematicSetup(lines=line, camera=IdealCamera(unbounded=True), laser=None,
                           schedule=ScheduleConfig("sequential"), max_steps=6000)
    for _ in range(3):
        T_star = octant_view(rng, margin=0.3)
        initial = np.stack([
            moved_in_octant(rng, T_star, margin=0.3) @ _rotation_pose(rng.normal(scale=0.6, size=3)) for _ in range(6)
        ])
        result = simulate(setup, T_star, initial)
        L_u = result.history.errors.lyapunov_u
        assert np.all(result.status == "converged")
        servoing = np.arange(len(L_u) - 1)[:, None] < result.steps
        assert np.all(np.diff(L_u, axis=0)[servoing & (L_u[:-1] > 1e-24)] < 0)
        assert np.all(result.errors.image < 1e-9) and np.all(result.errors.orientation < 1e-9)


def _rotation_pose(rotation_vector: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = so3_exp(rotation_vector)
    return T


def test_depth_control_is_in_the_null_space_of_the_image_lines(rng):
    """Eq (54): V_l ∥ u_l is orthogonal to every h_i of the trihedron, so it leaves the image lines unchanged."""
    lines, camera, laser = orthogonal_trihedron(), IdealCamera(unbounded=True), LaserPointer()
    for _ in range(100):
        obs = observe(octant_view(rng), lines, camera, laser, None)
        f = obs.features
        assert np.abs(f.h @ f.junction).max() < 1e-12
        h_dot = normal_rate(f.u, f.h, obs.depth, f.junction, np.zeros(3))
        assert np.abs(h_dot).max() < 1e-12


def test_theorem2_depth_weighted_law_decreases_lh_for_any_lines(rng):
    """Eq (47) with the true depths: L̇_h = −μ_h ‖Σ ε_i h̲_i / h_i‖² ≤ 0 (eq 69, B_i = I/h_i) for random line
    sets, and it matches a finite difference of L_h under the camera's motion."""
    from vs_lines.control import alignment_error, depth_weighted_translation_control

    camera, laser = IdealCamera(unbounded=True), LaserPointer()
    for _ in range(200):
        starts = rng.uniform(-0.4, 0.4, size=(4, 3))
        lines = LineSet(starts=starts, ends=starts + rng.normal(scale=0.3, size=(4, 3)))
        T_star = octant_view(rng, margin=0.6)
        T = moved_in_octant(rng, T_star, margin=0.6)
        desired = observe(T_star, lines, camera, laser, None).features
        current = observe(T, lines, camera, laser, None)
        f = current.features
        V = depth_weighted_translation_control(f.u, f.h, desired.h, current.depth, MU)
        epsilon = alignment_error(f.u, f.h, desired.h)
        expected = -MU * float(np.linalg.norm((epsilon / current.depth) @ f.h) ** 2)
        values = []
        for sign in (1.0, -1.0):  # a finite difference of L_h under the camera's own motion v = −V
            moved = T.copy()
            moved[:3, 3] += T[:3, :3] @ (-V) * sign * 1e-7
            h = observe(moved, lines, camera, laser, None).features.h
            values.append(0.5 * float(((h - desired.h) ** 2).sum()))
        assert (values[0] - values[1]) / 2e-7 == pytest.approx(expected, rel=1e-4, abs=1e-9)
        assert expected <= 0


def test_centred_rotation_decreases_its_lyapunov_function_under_pure_rotation(rng):
    """Under a rotation of the camera about its centre u_l turns with the edges, so the gated variant's
    W = (L_u + L₀ ln L_u)/κ₀ + (1 − u_lᵀu_l*) has Ẇ = −‖Ω‖²/(μ_u κ(L_u)) (finite difference); κ₀ = 0 is eq (43)
    and θ₀ = 0 the constant weight κ₀."""
    from vs_lines.control.rotation import (
        CENTRING_WEIGHT,
        centred_rotation_control,
        centring_weight,
        gate_level,
        rotation_lyapunov,
    )

    kappa, level = CENTRING_WEIGHT, gate_level(20.0)

    def W(u: np.ndarray, u_l: np.ndarray, u_star: np.ndarray, u_l_star: np.ndarray) -> float:
        L_u = float(rotation_lyapunov(u, u_star))
        return (L_u + level * np.log(L_u)) / kappa + 1.0 - float(u_l @ u_l_star)

    for _ in range(100):
        u_star, u_l_star = np.eye(3), rng.normal(size=3)
        u_l_star /= np.linalg.norm(u_l_star)
        R = so3_exp(rng.normal(size=3))
        u, u_l = u_star @ R.T, R @ u_l_star
        Omega = centred_rotation_control(u, u_star, u_l, u_l_star, MU, kappa, 20.0)
        values = [W(u @ turn.T, turn @ u_l, u_star, u_l_star) for turn in (so3_exp(Omega * 1e-6),
                                                                           so3_exp(-Omega * 1e-6))]
        weight = float(centring_weight(rotation_lyapunov(u, u_star), kappa, 20.0))
        assert (values[0] - values[1]) / 2e-6 == pytest.approx(-float(Omega @ Omega) / (MU * weight), rel=1e-5)
        np.testing.assert_allclose(centred_rotation_control(u, u_star, u_l, u_l_star, MU, kappa=0.0),
                                   rotation_control(u, u_star, MU), atol=1e-15)
        np.testing.assert_allclose(centring_weight(rotation_lyapunov(u, u_star), kappa, 0.0), kappa)


def test_centred_variant_keeps_the_view_where_the_papers_law_loses_it():
    """Hard starts 12 and 13 of the seeded 60–170° set (640×480 borders): eq (43) swings the trihedron out of
    view; plucker-visible keeps it and converges in full pose. The paper's law stays as it is."""
    from vs_lines.config.scenario import load_scenario
    from vs_lines.studies.sweep import SweepSpec, initial_offset

    scenario = load_scenario("complex")
    spec = SweepSpec(scenario, runs=20, min_rotation_deg=60, max_rotation_deg=170)
    desired = scenario.desired_pose()
    starts = desired @ np.stack([initial_offset(spec, spec.setup("plucker"), desired, run)[0] for run in (12, 13)])
    paper = simulate(spec.setup("plucker"), desired, starts, keep_history=False)
    variant = simulate(spec.setup("plucker-visible"), desired, starts, keep_history=False)
    assert np.all(paper.status == "lost_features")
    assert np.all(variant.status == "converged") and np.all(variant.translation_error_m < 1e-6)
