"""Image lines in pixels: a line is l = (a, b, c) with a² + b² = 1, and lᵀ(x, y, 1) is the signed distance of
pixel (x, y) from it [px]. Its direction is (−b, a).

Robust total-least-squares fit of edge points, and the least-squares junction of several lines.
"""

from __future__ import annotations

import numpy as np

from vs_lines.geometry.vectors import Array


def line_through(point: Array, direction: Array) -> Array:
    """The pixel line (3,) through ``point`` (2,) with unit ``direction`` (2,) [px]."""
    normal = np.array([direction[1], -direction[0]])
    return np.array([normal[0], normal[1], -normal @ point])


_SWAP_SIGN = np.array([-1.0, 1.0])


def perpendicular(vectors: Array) -> Array:
    """(x, y) → (−y, x) for vectors (..., 2)."""
    return vectors[..., 1::-1] * _SWAP_SIGN


def directions_of(lines: Array) -> Array:
    """Unit directions (..., 2) of pixel lines (..., 3): (−b, a)."""
    return perpendicular(lines[..., :2])


def line_direction(line: Array) -> Array:
    """Unit direction (2,) of a pixel line l = (a, b, c): (−b, a), the normal (a, b) turned by −90°."""
    return np.array([-line[1], line[0]])


def fit_lines(points: Array, weights: Array) -> Array:
    """Weighted total-least-squares lines (n, 3) through n point sets (n, m, 2) [px] with weights (n, m)
    (closed form: the minor axis of each weighted scatter); NaN where a set has no weight."""
    total = np.maximum(weights.sum(axis=1), 1e-300)  # an empty set gives a meaningless line, not a warning
    centre = (weights[..., None] * points).sum(axis=1) / total[:, None]  # (n, 2)
    d = points - centre[:, None, :]
    wd = weights[..., None] * d
    sxx, syy, sxy = (wd[..., 0] * d[..., 0]).sum(1), (wd[..., 1] * d[..., 1]).sum(1), (wd[..., 0] * d[..., 1]).sum(1)
    angle = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)  # direction of the major axis
    a, b = -np.sin(angle), np.cos(angle)
    return np.stack([a, b, -(a * centre[:, 0] + b * centre[:, 1])], axis=-1)


def robust_fit_lines(points: Array, valid: Array, threshold_sigma: float, iterations: int = 3) -> tuple[Array, Array]:
    """Lines (n, 3) fitted to point sets (n, m, 2) [px] where ``valid`` (n, m), and their inlier masks (n, m):
    TLS, then refits without points whose residual exceeds ``threshold_sigma`` robust standard deviations
    (1.4826 × the median absolute residual, at least 0.5 px / threshold_sigma), until the inliers settle."""
    inliers = valid
    lines = fit_lines(points, inliers.astype(float))
    rows = np.arange(len(lines))
    for _ in range(iterations):
        residual = np.abs(points[..., 0] * lines[:, :1] + points[..., 1] * lines[:, 1:2] + lines[:, 2:3])
        ranked = np.sort(np.where(inliers, residual, np.inf), axis=1)
        middle = ranked[rows, np.maximum(inliers.sum(axis=1) - 1, 0) // 2]
        sigma = np.maximum(1.4826 * middle, 0.5 / threshold_sigma)
        settled = inliers
        inliers = valid & (residual <= threshold_sigma * sigma[:, None])
        if np.array_equal(inliers, settled):
            break
        lines = fit_lines(points, inliers.astype(float))
    return lines, inliers


def junction_point(lines: Array) -> Array:
    """The point (2,) [px] minimising the sum of squared distances to lines (n, 3), n ≥ 2."""
    a, b, c = lines[:, 0], lines[:, 1], lines[:, 2]
    saa, sbb, sab, sac, sbc = a @ a, b @ b, a @ b, a @ c, b @ c  # normal equations, solved by Cramer's rule
    det = saa * sbb - sab * sab
    return np.array([(sab * sbc - sbb * sac) / det, (sab * sac - saa * sbc) / det])


def oriented(line: Array, direction: Array) -> Array:
    """``line`` with its sign flipped if needed so that its direction agrees with ``direction`` (2,)."""
    return line if line_direction(line) @ direction >= 0 else -line


def cross2(a: Array, b: Array) -> Array:
    """a_x b_y − a_y b_x of 2D vectors (..., 2); in image axes (y down) it is positive when b is clockwise
    from a on screen."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
