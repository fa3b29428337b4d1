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
