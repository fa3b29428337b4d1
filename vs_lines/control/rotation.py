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

    Theorem 1, as it truly is: L_u = ½ Σ‖u̲_i − u̲_i*‖² decreases, L̇_u = −μ_u ‖Σ u̲_i × u̲_i*‖² (eq 63), and
    stops decreasing exactly where Σ u̲_i × u̲_i* = 0. The paper says that happens only for u̲_i = ±u̲_i*; it
    does not. With u̲_i = R u̲_i* and M = Σ u̲_i* u̲_i*ᵀ, the sum is vee(R M − M Rᵀ), zero wherever R M is
    symmetric. For one line that is u̲ = ±u̲* (Proposition 2 holds); for the orthogonal trihedron (M = I) it is
    every rotation by π about any axis — L_u = 4, its maximum — although generically no u̲_i = −u̲_i*. Below π,
    Ω = 2 μ_u sin θ times the rotation axis, so the angle obeys θ̇ = −2 μ_u sin θ: the equilibrium
    u̲_i = u̲_i* attracts every start with θ(0) < π, and the half turns are an unstable invariant set
    (``tests/test_theorems.py`` shows both).

    Args:
        u: (..., n, 3) current unit directions.
        u_star: (..., n, 3) desired unit directions.
        mu_u: gain μ_u > 0 [1/s], scalar or (...,).
    """
    return _gain(mu_u) * orientation_error(u, u_star).sum(-2)


