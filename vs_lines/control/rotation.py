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




#: κ of :func:`centred_rotation_control`: the weight of the junction's view line against each edge's. Over 300
#: seeded hard starts (rotation 60–170°, no image borders) κ = 0 (eq 43), 1, 2, 4, 8 converged in 90, 95, 98,
#: 99.7 and 100 % of the runs.
CENTRING_WEIGHT = 8.0


def centred_rotation_control(u: Array, u_star: Array, u_l: Array, u_l_star: Array, mu_u: float | Array,
                             kappa: float = CENTRING_WEIGHT) -> Array:
    """Eq (43) with the junction's view line u̲_l as a fourth direction of weight κ:
    Ω = μ_u (Σ_i u̲_i × u̲_i* + κ u̲_l × u̲_l*), shape (..., 3) — not the paper's law, a variant that keeps the
    trihedron in view on large rotations.

    Why it holds: under a rotation of the camera about its centre u̲_l turns with the edges, so this is eq (43)
    for the weighted set {u̲_1, u̲_2, u̲_3, √κ u̲_l}: L = ½ (Σ‖u̲_i − u̲_i*‖² + κ‖u̲_l − u̲_l*‖²) decreases at
    L̇ = −‖Ω‖²/μ_u (eq 63's argument). The weighted term drives the junction's line of sight straight, along a
    great circle, to where it is taught, so the junction keeps to the front of the camera instead of the
    decoupled eq (43) swinging it behind. Translation also moves u̲_l (the edges' u̲_i do not move with it); the
    coupling vanishes at the goal, where u̲_l = u̲_l* once h̲_i = h̲_i*, and the closed loop is checked
    numerically (``tests/test_theorems.py``, the hard-start sweeps in the README).

    Args:
        u, u_star: (..., n, 3) current and desired edge directions.
        u_l, u_l_star: (..., 3) current and desired junction view lines.
        mu_u: gain μ_u > 0 [1/s]; kappa: κ ≥ 0 (0 gives eq 43).
    """
    return _gain(mu_u) * (orientation_error(u, u_star).sum(-2) + kappa * cross(u_l, u_l_star))
