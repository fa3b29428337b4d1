"""Control in rotation: eqs (33) and (43), Theorem 1.

Vectors (..., n, 3) in the camera frame; the output Ω is the paper's relative angular velocity [rad/s] (minus
the camera's, see :mod:`vs_lines.geometry.screw`).
"""

from __future__ import annotations

from vs_lines.control.gains import broadcast_gain as _gain
from vs_lines.geometry.vectors import Array, cross


def orientation_error(u: Array, u_star: Array) -> Array:
    """Eq (33): e_u = u̲ × u̲*, the classical error on the sphere, per line (..., n, 3)."""
    return cross(u, u_star)


def rotation_control(u: Array, u_star: Array, mu_u: float | Array) -> Array:
    """Eq (43): Ω = μ_u Σ_i u̲_i × u̲_i* (eq 39 for n = 1), shape (..., 3).

    Theorem 1: L_u = ½ Σ‖u̲_i − u̲_i*‖² strictly decreases (L̇_u = −μ_u ‖Σ u̲_i × u̲_i*‖², eq 63) unless
    u̲_i = ±u̲_i*; the equilibrium u̲_i = u̲_i* is asymptotically stable from any u̲_i(0) ≠ −u̲_i*.

    Args:
        u: (..., n, 3) current unit directions.
        u_star: (..., n, 3) desired unit directions.
        mu_u: gain μ_u > 0 [1/s], scalar or (...,).
    """
    return _gain(mu_u) * orientation_error(u, u_star).sum(-2)


