"""Image lines: eq (16) (the image line ℓ is the unit normal h̲ of its interpretation plane), its pixel form,
and the classical (ρ, θ) parameters of Chaumette / ViSP's ``vpFeatureLine``.

A normalized image point x = (x, y, 1) = K⁻¹ p lies on ℓ iff h̲ᵀx = 0. The orientation of h̲ is kept: (ρ, θ)
with θ ∈ (−π, π] is a one-to-one chart of oriented image lines.
"""

from __future__ import annotations

import numpy as np

from vs_lines.errors import GeometryError
from vs_lines.geometry.vectors import Array, normalize

_AT_INFINITY = 1e-12


def _in_plane_norm(line: Array) -> Array:
    length = np.hypot(line[..., 0], line[..., 1])
    if np.any(length <= _AT_INFINITY):
        raise GeometryError("the interpretation plane is parallel to the image plane: the image line is at "
                            "infinity and has no (ρ, θ) or pixel form")
    return length


def pixel_line(h: Array, K: Array) -> Array:
    """The image line in pixels, l = K⁻ᵀh̲ scaled so that (l₀, l₁) is unit: lᵀ(px, py, 1) is a signed
    distance in pixels. Shape (..., 3)."""
    line = np.asarray(h, dtype=float) @ np.linalg.inv(K)
    return line / _in_plane_norm(line)[..., None]


def normal_from_pixel_line(line_px: Array, K: Array) -> Array:
    """The unit interpretation-plane normal h̲ = Kᵀl / ‖Kᵀl‖ of a pixel line l (inverse of :func:`pixel_line`)."""
    return normalize(np.asarray(line_px, dtype=float) @ K)


def rho_theta(h: Array) -> tuple[Array, Array]:
    """(ρ, θ) of the normalized image line x cos θ + y sin θ = ρ, θ ∈ (−π, π], from h̲ (..., 3).

    h̲ ∝ (cos θ, sin θ, −ρ), so ρ is in normalized image units (divide pixels by the focal length).
    """
    h = np.asarray(h, dtype=float)
    length = _in_plane_norm(h)
    return -h[..., 2] / length, np.arctan2(h[..., 1], h[..., 0])


def normal_from_rho_theta(rho: Array, theta: Array) -> Array:
    """The unit normal h̲ ∝ (cos θ, sin θ, −ρ) of the oriented image line (ρ, θ); shape (..., 3)."""
    rho, theta = np.asarray(rho, dtype=float), np.asarray(theta, dtype=float)
    return normalize(np.stack([np.cos(theta), np.sin(theta), -rho], axis=-1))
