"""Image lines in pixels: a line is l = (a, b, c) with a² + b² = 1, and lᵀ(x, y, 1) is the signed distance of
pixel (x, y) from it [px]. Its direction is (−b, a).

The least-squares junction of several lines.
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


def complex_directions(lines: Array) -> Array:
    """Unit directions of pixel lines (n, 3) as complex numbers d_x + i d_y (n,): turning by an angle φ is a
    product with e^{iφ}, conj(a) b holds aᵀb and a_x b_y − a_y b_x, and i d is :func:`perpendicular`."""
    return lines[:, 0] * 1j - lines[:, 1]


def line_direction(line: Array) -> Array:
    """Unit direction (2,) of a pixel line l = (a, b, c): (−b, a), the normal (a, b) turned by −90°."""
    return np.array([-line[1], line[0]])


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
