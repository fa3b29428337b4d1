"""Vectorised 3-vector helpers on arrays of shape (..., 3).

``np.cross`` costs about 17 µs per call on a (3, 3) array here; :func:`cross` costs 2.4 µs on small arrays and
stays vectorised on large batches. All broadcast over leading dimensions, which the control laws and the
batched kinematic simulator rely on.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from vs_lines.errors import GeometryError

#: Arrays of floats, or of booleans for masks; shapes are given in the docstrings.
Array = NDArray[Any]

_I = np.array([1, 2, 0])
_J = np.array([2, 0, 1])
_SMALL = 64  # elements: below this, ``take`` (few calls) wins; above, component slices (no gather) win


def cross(a: Array, b: Array) -> Array:
    """Cross product a × b over the last axis, broadcasting leading dimensions."""
    if a.size <= _SMALL and b.size <= _SMALL:
        return a.take(_I, -1) * b.take(_J, -1) - a.take(_J, -1) * b.take(_I, -1)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], -1)


def dot(a: Array, b: Array) -> Array:
    """Scalar product aᵀb over the last axis, keeping leading dimensions."""
    return (a * b).sum(-1)


def norm(a: Array) -> Array:
    """Euclidean norm over the last axis."""
    return np.sqrt(dot(a, a))


def normalize(a: Array) -> Array:
    """a / ‖a‖ over the last axis; the caller guarantees a ≠ 0 (see :func:`unit`)."""
    return a / norm(a)[..., None]


def skew(a: Array) -> Array:
    """The antisymmetric matrix [a]× with [a]× b = a × b (the paper's As(a)); shape (..., 3, 3)."""
    a = np.asarray(a, dtype=float)
    zero = np.zeros(a.shape[:-1])
    x, y, z = a[..., 0], a[..., 1], a[..., 2]
    return np.stack(
        [np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2
    )


def as_vector3(value: object, name: str) -> Array:
    """A finite float array of shape (3,), or a :class:`GeometryError` naming ``name``."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise GeometryError(f"{name} must be a 3-vector of numbers, got {value!r}") from exc
    if array.shape != (3,):
        raise GeometryError(f"{name} must have shape (3,), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise GeometryError(f"{name} must be finite, got {array.tolist()}")
    return array


def unit(value: object, name: str, eps: float = 1e-12) -> Array:
    """``value`` normalised to unit length, or a :class:`GeometryError` if it is (numerically) zero."""
    array = as_vector3(value, name)
    length = float(np.linalg.norm(array))
    if length <= eps:
        raise GeometryError(f"{name} must be non-zero to define a direction, got {array.tolist()}")
    return array / length
