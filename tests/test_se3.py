"""SE(3) helpers: exponential and logarithm, batched, and the camera look-at convention."""

from __future__ import annotations

import numpy as np
import pytest

from vs_lines.errors import GeometryError
from vs_lines.geometry import inverse, look_at, make_pose, pose_error, se3_exp, so3_exp, so3_log


def test_so3_log_inverts_exp_over_the_whole_range(rng):
    """log(exp(r)) = r for angles in [0, π), batched, including tiny and near-π angles."""
    axes = rng.normal(size=(400, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate([rng.uniform(0, np.pi - 1e-6, 396), [0.0, 1e-10, np.pi - 1e-4, np.pi - 1e-7]])
    r = axes * angles[:, None]
    assert np.allclose(so3_log(so3_exp(r)), r, atol=1e-6)
    R = so3_exp(r)
    assert np.allclose(np.swapaxes(R, 1, 2) @ R, np.eye(3), atol=1e-12)


def test_se3_exp_is_the_flow_of_a_constant_screw(rng):
    """exp(ξ(a+b)) = exp(ξa) exp(ξb) and d/dt exp(ξt)|₀ = ξ^ (the body twist)."""
    for _ in range(50):
        xi = rng.normal(size=6)
        assert np.allclose(se3_exp(xi * 0.7), se3_exp(xi * 0.3) @ se3_exp(xi * 0.4), atol=1e-12)
        eps = 1e-6
        derivative = (se3_exp(xi * eps) - se3_exp(-xi * eps)) / (2 * eps)
        assert np.allclose(derivative[:3, 3], xi[:3], atol=1e-8)
        assert np.allclose(derivative[:3, :3], -derivative[:3, :3].T, atol=1e-8)
        assert np.allclose([derivative[2, 1], derivative[0, 2], derivative[1, 0]], xi[3:], atol=1e-8)


def test_inverse_and_pose_error(rng):
    """T⁻¹T = I; pose_error gives the translation distance and the relative rotation angle."""
    T = make_pose(so3_exp(rng.normal(size=3)), rng.normal(size=3))
    assert np.allclose(inverse(T) @ T, np.eye(4), atol=1e-12)
    moved = T @ make_pose(so3_exp(np.array([0.0, 0.3, 0.0])), np.zeros(3))
    moved[:3, 3] += [0.0, 0.0, 0.25]
    translation, rotation = pose_error(moved, T)
    assert translation == pytest.approx(0.25) and rotation == pytest.approx(0.3)


def test_look_at_uses_computer_vision_axes():
    """z along the view direction, image y opposite to `up`, x = y × z (x right, y down, z forward)."""
    T = look_at([0, 0, 2.0], [0, 0, -1.0], [0, 1.0, 0])
    assert np.allclose(T[:3, 2], [0, 0, -1]) and np.allclose(T[:3, 1], [0, -1, 0]) and np.allclose(T[:3, 0], [1, 0, 0])
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)
    with pytest.raises(GeometryError, match="parallel"):
        look_at([0, 0, 2.0], [0, 0, -1.0], [0, 0, 1.0])


ANGLES = [0.0, 1e-14, 1e-10, 1e-8, 1e-6, 1e-4, 1e-3, 1e-2 * (1 - 1e-12), 1e-2, 0.3, 2.0, np.pi - 1e-6, np.pi, 3.5, 10.0]


def exp_in_extended_precision(xi: np.ndarray) -> np.ndarray:
    """exp(ξ) by the closed forms in long double (64-bit mantissa on x86): a reference for angles ≥ 1e-4."""
    v, w = xi[:3].astype(np.longdouble), xi[3:].astype(np.longdouble)
    theta = np.sqrt((w * w).sum())
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]], dtype=np.longdouble)
    a, b, c = np.sin(theta) / theta, 2 * (np.sin(theta / 2) / theta) ** 2, (theta - np.sin(theta)) / theta**3
    T = np.eye(4, dtype=np.longdouble)
    T[:3, :3] += a * K + b * K @ K
    T[:3, 3] = (np.eye(3, dtype=np.longdouble) + b * K + c * K @ K) @ v
    return T.astype(float)


def random_screws(rng, angle: float, count: int = 20) -> list[np.ndarray]:
    """Screws with random axes and translations (norms from 1e-9 to 5 m) and rotation ``angle`` [rad]."""
    axes = rng.normal(size=(count, 3))
    v = rng.normal(size=(count, 3)) * rng.choice([1e-9, 1.0, 5.0], size=(count, 1))
    return list(np.concatenate([v, angle * axes / np.linalg.norm(axes, axis=1, keepdims=True)], axis=1))


@pytest.mark.parametrize("angle", ANGLES)
def test_single_screw_route_matches_pinocchio_exp6(rng, angle):
    """The scalar route of a (6,) screw equals Pinocchio's exp6 (linear first, as here) at zero, tiny,
    series-boundary, moderate and beyond-π rotation angles; the tolerance is Pinocchio's own error at small
    angles (1.2e-13 at 1e-3 rad against a long-double reference, where this route's is 2e-15)."""
    pin = pytest.importorskip("pinocchio")
    for xi in random_screws(rng, angle):
        np.testing.assert_allclose(se3_exp(xi), pin.exp6(xi).homogeneous, rtol=0, atol=1e-12 * max(1.0, angle))


@pytest.mark.parametrize("angle", [a for a in ANGLES if a >= 1e-4])
def test_single_screw_route_is_exact_to_double_precision(rng, angle):
    """Against the closed forms in extended precision the scalar route is within 1e-14 (series below 1e-2 rad,
    half-angle b: no cancellation)."""
    for xi in random_screws(rng, angle):
        np.testing.assert_allclose(se3_exp(xi), exp_in_extended_precision(xi), rtol=0, atol=1e-14 * max(1.0, angle))


def test_single_and_batched_routes_agree(rng):
    """(6,), (1, 6) and rows of a (B, 6) batch give the same poses; the batched path keeps its shape."""
    screws = rng.normal(size=(7, 6)) * [1, 1, 1, 2, 2, 2]
    screws[0, 3:] = 0.0  # pure translation
    screws[1, 3:] = 1e-9
    batched = se3_exp(screws)
    assert batched.shape == (7, 4, 4) and se3_exp(screws[:1]).shape == (1, 4, 4)
    for xi, T in zip(screws, batched, strict=True):
        np.testing.assert_allclose(se3_exp(xi), T, rtol=0, atol=1e-13)
        np.testing.assert_array_equal(se3_exp(xi[None])[0], se3_exp(xi))
    assert se3_exp(screws.reshape(7, 1, 6)).shape == (7, 1, 4, 4)
