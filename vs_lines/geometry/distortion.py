"""Lens distortion, OpenCV's model (Brown–Conrady, five coefficients), on normalized image coordinates.

An ideal (pinhole) point x = (x, y) = K⁻¹ (u, v, 1) is imaged at the distorted point

    r² = x² + y²,   radial = 1 + k1 r² + k2 r⁴ + k3 r⁶
    x_d = x · radial + 2 p1 x y + p2 (r² + 2 x²)
    y_d = y · radial + p1 (r² + 2 y²) + 2 p2 x y

with ``coefficients`` = (k1, k2, p1, p2, k3), the order of OpenCV's ``distCoeffs``. :func:`distort` is this
map; :func:`undistort` inverts it by Newton's method (exact to 1e-12 where the map is one-to-one);
:func:`folds` tells whether the map folds over inside an image (a barrel k1 < 0 alone does beyond
r = 1/√(−3 k1)), where no lens could give that image. :func:`render_margin` is how much wider than the image
an ideal render must be so that every distorted pixel has an ideal point to come from.

Imports numpy only.
"""

from __future__ import annotations

import math

import numpy as np

from vs_lines.geometry.vectors import Array

NO_DISTORTION = (0.0, 0.0, 0.0, 0.0, 0.0)
_NEWTON_STEPS = 30
_CONVERGED = 1e-12  # [normalized units]


def is_distorted(coefficients: tuple[float, ...] | Array) -> bool:
    """Whether any of the five coefficients is non-zero."""
    return bool(np.any(np.asarray(coefficients, dtype=float) != 0.0))


def distort(x: Array, y: Array, coefficients: tuple[float, ...] | Array) -> tuple[Array, Array]:
    """The distorted normalized coordinates (x_d, y_d) of ideal ones (x, y) (any equal shapes)."""
    k1, k2, p1, p2, k3 = (float(c) for c in coefficients)
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xy = x * y
    return x * radial + 2.0 * p1 * xy + p2 * (r2 + 2.0 * x * x), y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * xy


def distortion_jacobian(x: Array, y: Array, coefficients: tuple[float, ...] | Array) -> tuple[Array, ...]:
    """∂(x_d, y_d)/∂(x, y) at ideal (x, y): the four entries (a, b, c, d) = (∂x_d/∂x, ∂x_d/∂y, ∂y_d/∂x, ∂y_d/∂y)."""
    k1, k2, p1, p2, k3 = (float(c) for c in coefficients)
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    g = 2.0 * k1 + r2 * (4.0 * k2 + 6.0 * k3 * r2)  # ∂radial/∂x = g x, ∂radial/∂y = g y
    cross = g * x * y + 2.0 * p1 * x + 2.0 * p2 * y
    return (radial + g * x * x + 2.0 * p1 * y + 6.0 * p2 * x, cross,
            cross, radial + g * y * y + 6.0 * p1 * y + 2.0 * p2 * x)


def undistort(x_d: Array, y_d: Array, coefficients: tuple[float, ...] | Array) -> tuple[Array, Array]:
    """The ideal normalized coordinates (x, y) whose distorted image is (x_d, y_d): Newton's method from
    (x_d, y_d). NaN where it does not converge (beyond a fold of the map)."""
    x_d, y_d = np.asarray(x_d, dtype=float), np.asarray(y_d, dtype=float)
    x, y = x_d.copy(), y_d.copy()
    for _ in range(_NEWTON_STEPS):
        fx, fy = distort(x, y, coefficients)
        ex, ey = fx - x_d, fy - y_d
        a, b, c, d = distortion_jacobian(x, y, coefficients)
        det = a * d - b * c
        with np.errstate(divide="ignore", invalid="ignore"):
            x, y = x - (d * ex - b * ey) / det, y - (a * ey - c * ex) / det
        if not np.any(np.abs(ex) + np.abs(ey) >= _CONVERGED):  # NaN (no point) compares False
            break
    fx, fy = distort(x, y, coefficients)
    bad = ~(np.abs(fx - x_d) + np.abs(fy - y_d) < 1e-9)
    return np.where(bad, np.nan, x), np.where(bad, np.nan, y)


def pixels_to_normalized(K: Array, u: Array, v: Array) -> tuple[Array, Array]:
    """Normalized coordinates of pixels (u, v) [px] for intrinsics K (3, 3) without skew."""
    return (u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1]


def normalized_to_pixels(K: Array, x: Array, y: Array) -> tuple[Array, Array]:
    """Pixels (u, v) [px] of normalized coordinates (x, y) for intrinsics K (3, 3) without skew."""
    return K[0, 0] * x + K[0, 2], K[1, 1] * y + K[1, 2]


def _border_pixels(width: int, height: int, count: int = 64) -> tuple[Array, Array]:
    """Points (u, v) [px] along the border of a width × height image (its outermost pixel centres)."""
    s = np.linspace(0.0, 1.0, count)
    u = np.concatenate([s * (width - 1), s * (width - 1), np.zeros(count), np.full(count, width - 1.0)])
    v = np.concatenate([np.zeros(count), np.full(count, height - 1.0), s * (height - 1), s * (height - 1)])
    return u, v


def folds(coefficients: tuple[float, ...] | Array, K: Array, width: int, height: int) -> float | None:
    """The smallest image radius [px from the principal point] at which the distortion stops being one-to-one
    (its Jacobian's determinant ≤ 0 on the way out to the image's border, or a border pixel with no ideal
    point), or None when it is one-to-one over the whole image."""
    u, v = _border_pixels(width, height)
    x, y = undistort(*pixels_to_normalized(K, u, v), coefficients)
    if not np.all(np.isfinite(x)):
        outside = ~np.isfinite(x)
        return float(np.min(np.hypot(u[outside] - K[0, 2], v[outside] - K[1, 2])))
    t = np.linspace(0.0, 1.0, 200)[:, None]
    a, b, c, d = distortion_jacobian(t * x, t * y, coefficients)  # along the rays from the centre
    bad = (a * d - b * c) <= 0.0
    if not bad.any():
        return None
    xd, yd = distort(t * x, t * y, coefficients)
    pu, pv = normalized_to_pixels(K, xd, yd)
    return float(np.min(np.hypot(pu[bad] - K[0, 2], pv[bad] - K[1, 2])))


def render_margin(coefficients: tuple[float, ...] | Array, K: Array, width: int, height: int) -> tuple[int, int]:
    """Pixels (mx, my) an ideal render with the same focal length must extend beyond each side of the
    width × height image so that the ideal point of every distorted pixel lies inside it, with two pixels to
    spare for interpolation ((0, 0) without distortion)."""
    if not is_distorted(coefficients):
        return 0, 0
    u, v = _border_pixels(width, height)
    pu, pv = normalized_to_pixels(K, *undistort(*pixels_to_normalized(K, u, v), coefficients))
    mx = max(0.0, -float(np.nanmin(pu)), float(np.nanmax(pu)) - (width - 1))
    my = max(0.0, -float(np.nanmin(pv)), float(np.nanmax(pv)) - (height - 1))
    return math.ceil(mx) + 2, math.ceil(my) + 2
