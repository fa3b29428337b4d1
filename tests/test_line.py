"""Binormalized Plücker coordinates: constraints, constructors, frame changes and bad input (Definition 1)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vs_lines.errors import GeometryError, VsLinesError
from vs_lines.geometry import BinormalizedLine, so3_exp

coordinate = st.floats(-5.0, 5.0, allow_nan=False)
vector = st.tuples(coordinate, coordinate, coordinate).map(np.array)


def assert_constraints(line: BinormalizedLine) -> None:
    assert abs(np.linalg.norm(line.u) - 1.0) < 1e-12
    assert abs(np.linalg.norm(line.h) - 1.0) < 1e-12
    assert abs(line.u @ line.h) < 1e-12
    assert line.depth > 0


@settings(max_examples=300, deadline=None)
@given(vector, vector)
def test_from_points_keeps_constraints_and_contains_both_points(p, q):
    """from_points: unit u, unit h, uᵀh = 0, and both points lie on the line oriented p → q."""
    if np.linalg.norm(q - p) < 1e-3 or np.linalg.norm(np.cross(p, q - p)) < 1e-3 * np.linalg.norm(q - p):
        return  # coincident points or a line (nearly) through the origin: covered by the error tests
    line = BinormalizedLine.from_points(p, q)
    assert_constraints(line)
    for point in (p, q):
        assert np.allclose(np.cross(point, line.u), line.moment, atol=1e-9)
    assert (q - p) @ line.u > 0


@settings(max_examples=300, deadline=None)
@given(vector, vector, vector, vector)
def test_transformed_keeps_constraints_and_moves_points(p, q, rotation_vector, t):
    """transformed(R, t) keeps the constraints and equals the line through the transformed points."""
    if np.linalg.norm(q - p) < 1e-3:
        return
    R = so3_exp(rotation_vector)
    p_new, q_new = R @ p + t, R @ q + t
    distances = (np.linalg.norm(np.cross(p, q - p)), np.linalg.norm(np.cross(p_new, q_new - p_new)))
    if min(distances) / np.linalg.norm(q - p) < 1e-3:
        return  # (nearly) through the origin in either frame
    moved = BinormalizedLine.from_points(p, q).transformed(R, t)
    assert_constraints(moved)
    direct = BinormalizedLine.from_points(p_new, q_new)
    assert np.allclose(moved.u, direct.u, atol=1e-9)
    assert np.allclose(moved.h, direct.h, atol=1e-9)
    assert moved.depth == pytest.approx(direct.depth, rel=1e-9, abs=1e-12)


def test_closest_point_is_on_the_line_and_closest(rng):
    """Remark 2: H = depth · u × h is on the line, orthogonal to u, at distance depth."""
    for _ in range(100):
        point, direction = rng.normal(size=3), rng.normal(size=3)
        line = BinormalizedLine.from_point_direction(point, direction)
        H = line.closest_point()
        assert np.allclose(np.cross(H, line.u), line.moment, atol=1e-12)
        assert abs(H @ line.u) < 1e-12
        assert np.linalg.norm(H) == pytest.approx(line.depth, rel=1e-12)


def test_from_plucker_accepts_projective_coordinates():
    """from_plucker divides (u, h) by ‖u‖ (eqs 6-8) and recovers depth = ‖h‖/‖u‖."""
    line = BinormalizedLine.from_plucker([0.0, 0.0, 2.0], [4.0, 0.0, 0.0])
    assert np.allclose(line.u, [0, 0, 1]) and np.allclose(line.h, [1, 0, 0])
    assert line.depth == pytest.approx(2.0)


def test_reversing_a_line_flips_u_and_h_together():
    """Orientation: q → p reverses u and h, keeps depth (docs/architecture.md, frames and signs)."""
    p, q = np.array([0.1, 0.2, 1.0]), np.array([0.4, -0.3, 1.5])
    forward, backward = BinormalizedLine.from_points(p, q), BinormalizedLine.from_points(q, p)
    assert np.allclose(backward.u, -forward.u) and np.allclose(backward.h, -forward.h)
    assert backward.depth == pytest.approx(forward.depth)


@pytest.mark.parametrize(
    "build, message",
    [
        (lambda: BinormalizedLine.from_points([0, 0, 1], [0, 0, 2]), "optical centre"),
        (lambda: BinormalizedLine.from_points([1, 2, 3], [1, 2, 3]), "distinct"),
        (lambda: BinormalizedLine.from_points([np.nan, 0, 1], [1, 0, 1]), "finite"),
        (lambda: BinormalizedLine.from_points([0, 1], [1, 0, 1]), "shape"),
        (lambda: BinormalizedLine.from_point_direction([0, 1, 1], [0, 0, 0]), "non-zero"),
        (lambda: BinormalizedLine.from_plucker([0, 0, 1], [0, 0, 1]), "orthogonal"),
        (lambda: BinormalizedLine(u=[0, 0, 1], h=[0, 1, 1], depth=1.0), "unit"),
        (lambda: BinormalizedLine(u=[0, 0, 1], h=[0, 0, 1], depth=1.0), "orthogonal"),
        (lambda: BinormalizedLine(u=[0, 0, 1], h=[0, 1, 0], depth=0.0), "depth"),
        (lambda: BinormalizedLine(u=[0, 0, 1], h=[0, 1, 0], depth=np.inf), "depth"),
        (lambda: BinormalizedLine.from_points([1, 0, 1], [1, 1, 1]).transformed(np.eye(3) * 2, [0, 0, 0]),
         "rotation"),
        (lambda: BinormalizedLine.from_points([1, 0, 1], [1, 1, 1]).transformed(np.eye(3), [0, 0]), "shape"),
    ],
)
def test_bad_input_raises_the_package_error(build, message):
    """Degenerate or malformed input raises GeometryError (a VsLinesError) naming the problem."""
    with pytest.raises(GeometryError, match=message) as info:
        build()
    assert isinstance(info.value, VsLinesError)


def test_values_are_frozen():
    """A line is a frozen value: neither its fields nor its arrays can be changed."""
    line = BinormalizedLine.from_points([1, 0, 1], [1, 1, 1])
    with pytest.raises(AttributeError):
        line.depth = 2.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        line.u[0] = 3.0
