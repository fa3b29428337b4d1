"""Image lines (eq 16), their pixel form, (ρ, θ) and the intrinsics."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_line

from vs_lines.errors import GeometryError
from vs_lines.geometry import (
    BinormalizedLine,
    intrinsics,
    normal_from_pixel_line,
    normal_from_rho_theta,
    pixel_line,
    project,
    rho_theta,
)

K = intrinsics(60.0, 640, 480)


def test_intrinsics_follow_fovy_and_mujoco_principal_point():
    """f = (H/2)/tan(fovy/2); principal point at ((W−1)/2, (H−1)/2)."""
    assert K[1, 1] == pytest.approx(240.0 / np.tan(np.radians(30.0)))
    assert K[0, 0] == K[1, 1]
    assert (K[0, 2], K[1, 2]) == (319.5, 239.5)
    top = project(K, np.array([0.0, -np.tan(np.radians(30.0)), 1.0]))
    assert top[1] == pytest.approx(-0.5)  # the top edge of the sensor, half a pixel above the first centre


@pytest.mark.parametrize(
    "fovy, width, height", [(-10.0, 640, 480), (180.0, 640, 480), (60.0, 0, 480), (60.0, 640.0, 480)]
)
def test_intrinsics_reject_bad_input(fovy, width, height):
    """Non-positive or ≥180° fovy, non-positive or non-integer sizes raise GeometryError."""
    with pytest.raises(GeometryError):
        intrinsics(fovy, width, height)


def test_projected_points_lie_on_the_pixel_line(rng):
    """Eq (16): every projected point of the 3D line satisfies lᵀp = 0, l = K⁻ᵀh, in pixels."""
    for _ in range(100):
        anchor = rng.uniform([-1.0, -1.0, 0.5], [1.0, 1.0, 3.0])
        line = BinormalizedLine.from_point_direction(anchor, rng.normal(size=3))
        points = anchor + np.outer(rng.uniform(-0.2, 0.2, size=10), line.u)
        pixels = project(K, points)
        l_px = pixel_line(line.h, K)
        assert np.abs(np.c_[pixels, np.ones(len(pixels))] @ l_px).max() < 1e-6
        assert np.allclose(normal_from_pixel_line(l_px, K), line.h)


def test_pixel_line_value_is_a_signed_distance_in_pixels():
    """(l₀, l₁) is unit, so lᵀ(p, 1) is the distance in pixels to the line."""
    line = BinormalizedLine.from_points([0.0, 0.0, 1.0], [0.0, 1.0, 1.0])  # the vertical image line x = 0
    l_px = pixel_line(line.h, K)
    assert abs(l_px @ [K[0, 2] + 7.0, 100.0, 1.0]) == pytest.approx(7.0)


def test_rho_theta_round_trip_keeps_orientation(rng):
    """(ρ, θ) with θ ∈ (−π, π] is one-to-one on oriented lines: h → (ρ, θ) → h exactly."""
    for _ in range(200):
        h = random_line(rng).h
        rho, theta = rho_theta(h)
        assert -np.pi < theta <= np.pi
        assert np.allclose(normal_from_rho_theta(rho, theta), h)
        x = np.array([np.cos(theta), np.sin(theta)]) * rho  # the foot of the normal is on the line
        assert abs(h @ [x[0], x[1], 1.0]) < 1e-12


def test_line_at_infinity_has_no_rho_theta():
    """An interpretation plane parallel to the image plane (h = ±z) raises GeometryError."""
    with pytest.raises(GeometryError, match="infinity"):
        rho_theta(np.array([0.0, 0.0, 1.0]))
