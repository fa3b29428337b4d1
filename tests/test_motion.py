"""Motion equations (20), (26), (29) and the interaction matrix (30), against finite differences of a real
camera motion: the camera pose stepped by the SE(3) exponential of its screw, the static line re-expressed."""

from __future__ import annotations

import numpy as np
from conftest import random_line

from vs_lines.geometry import (
    BinormalizedLine,
    camera_screw,
    depth_rate,
    direction_rate,
    inverse,
    normal_rate,
    paper_screw,
    se3_exp,
)

EPS = 1e-6


def line_seen_after(line: BinormalizedLine, screw: np.ndarray, seconds: float) -> BinormalizedLine:
    """The static line in the camera frame after the camera moved for ``seconds`` at ``screw``."""
    T_new_old = inverse(se3_exp(screw * seconds))
    return line.transformed(T_new_old[:3, :3], T_new_old[:3, 3])


def finite_difference(line: BinormalizedLine, screw: np.ndarray) -> np.ndarray:
    """Central difference of (h, u, depth) under the camera motion."""
    return (line_seen_after(line, screw, EPS).as_vector() - line_seen_after(line, screw, -EPS).as_vector()) / (
        2 * EPS
    )


def assert_relative(numeric: np.ndarray, analytic: np.ndarray, tol: float = 1e-6) -> None:
    assert np.linalg.norm(numeric - analytic) <= tol * max(np.linalg.norm(analytic), 1.0)


def test_interaction_matrix_matches_camera_motion(rng):
    """L @ (v, ω) equals d/dt (h, u, depth) of a real camera motion, 500 random lines and screws, 1e-6."""
    for _ in range(500):
        line, screw = random_line(rng), rng.normal(size=6)
        assert_relative(finite_difference(line, screw), line.interaction_matrix() @ screw)


def test_motion_equations_match_camera_motion(rng):
    """Eqs (20), (26), (29) with (V, Ω) = −(v, ω) match the finite differences of u, depth and h."""
    for _ in range(500):
        line, screw = random_line(rng), rng.normal(size=6)
        numeric = finite_difference(line, screw)
        V, Omega = paper_screw(screw)
        assert_relative(numeric[3:6], direction_rate(line.u, Omega))
        assert_relative(numeric[6:7], np.atleast_1d(depth_rate(line.u, line.h, V)))
        assert_relative(numeric[0:3], normal_rate(line.u, line.h, line.depth, V, Omega))


def test_paper_matrix_is_minus_the_camera_matrix(rng):
    """Eq (30) as printed acts on the paper's relative screw, which is minus the camera screw."""
    line, screw = random_line(rng), rng.normal(size=6)
    V, Omega = paper_screw(screw)
    assert np.allclose(line.interaction_matrix_paper() @ np.concatenate([V, Omega]), line.interaction_matrix() @ screw)
    assert np.allclose(camera_screw(V, Omega), screw)


def test_interaction_matrix_null_space(rng):
    """Eqs (22)-(23): Ω = λu, V = μu + λ·depth·h leave the line unchanged (camera screw = minus that)."""
    for _ in range(50):
        line = random_line(rng)
        lam, mu = rng.normal(size=2)
        V, Omega = mu * line.u + lam * line.moment, lam * line.u
        assert np.allclose(line.interaction_matrix() @ camera_screw(V, Omega), 0.0, atol=1e-12)


def test_propagated_directions_match_a_real_camera_rotation(rng):
    """Eq (20) integrated over a step: exp(−[ω] dt) u is the static line's direction after the camera turned."""
    from vs_lines.geometry.motion import propagate_directions

    for _ in range(100):
        line, screw = random_line(rng), rng.normal(size=6)
        assert np.allclose(propagate_directions(line.u[None], screw, 0.05)[0], line_seen_after(line, screw, 0.05).u,
                           atol=1e-12)
