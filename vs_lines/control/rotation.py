"""Control in rotation: eqs (33) and (43), Theorem 1, and the view-keeping variant of eq (43).

Vectors (..., n, 3) in the camera frame; the output Ω is the paper's relative angular velocity [rad/s] (minus
the camera's, see :mod:`vs_lines.geometry.screw`).
"""

from __future__ import annotations

import math

import numpy as np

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


#: κ₀ of :func:`centring_weight`: the junction view line's weight against each edge's, far from the goal.
#: Chosen by ``scripts/visibility_study.py`` (table in ``docs/comparison/visibility-law.md``).
CENTRING_WEIGHT = 8.0
#: θ₀ of :func:`centring_weight` [deg]: the rotation angle (of the orthogonal trihedron) at which the centring
#: weight has fallen to κ₀/2; 0 keeps κ₀ everywhere (the ungated variant of the previous version).
CENTRING_GATE_DEG = 10.0


def rotation_lyapunov(u: Array, u_star: Array) -> Array:
    """Theorem 1's L_u = ½ Σ_i ‖u̲_i − u̲_i*‖² (A.1), shape (...); 2(1 − cos θ) for the orthogonal trihedron
    turned by θ."""
    return 0.5 * ((u - u_star) ** 2).sum((-1, -2))


def gate_level(gate_deg: float) -> float:
    """L₀ = 2(1 − cos θ₀): L_u of the orthogonal trihedron turned by θ₀ [deg]."""
    return 2.0 * (1.0 - math.cos(math.radians(gate_deg)))


def centring_weight(lyapunov_u: Array, kappa: float = CENTRING_WEIGHT,
                    gate_deg: float = CENTRING_GATE_DEG) -> Array:
    """κ(L_u) = κ₀ L_u / (L_u + L₀), L₀ = :func:`gate_level` (θ₀), shape (...): about κ₀ for large rotations,
    κ₀/2 at θ₀, and O(θ²) → 0 at the goal, so that κ(L_u) (u̲_l × u̲_l*) is O(‖e‖³) and leaves the closed
    loop's linearisation that of eq (43). θ₀ = 0 gives the constant κ₀."""
    level = gate_level(gate_deg)
    if level == 0.0:
        return np.full(np.shape(lyapunov_u), kappa)
    lyapunov_u = np.asarray(lyapunov_u, dtype=float)
    return kappa * lyapunov_u / (lyapunov_u + level)


def centred_rotation_control(u: Array, u_star: Array, u_l: Array, u_l_star: Array, mu_u: float | Array,
                             kappa: float = CENTRING_WEIGHT, gate_deg: float = CENTRING_GATE_DEG) -> Array:
    """Eq (43) with the junction's view line u̲_l as a fourth direction of gated weight κ(L_u):
    Ω = μ_u (Σ_i u̲_i × u̲_i* + κ(L_u) u̲_l × u̲_l*), shape (..., 3) (:func:`centring_weight`) — not the
    paper's law, a variant that keeps the trihedron in view on large rotations.

    What holds:

    - At the goal (proven): κ(L_u) = O(θ²) and u̲_l × u̲_l* = O(‖e‖), so the added term is O(‖e‖³) and the
      linearisation is eq (43)'s: −2 μ_u on the three rotations for the orthogonal trihedron, and no
      dependence on the translation, which moves u̲_l but not the u̲_i (a pure translation gives κ = 0, hence
      no rotation at all). ``tests/test_linearisation.py`` measures the whole loop's eigenvalues.
    - Under a rotation of the camera about its centre (proven): u̲_l turns with the edges, so L̇_u = −Ωᵀ Σ u̲_i
      × u̲_i* and L̇_l = −Ωᵀ u̲_l × u̲_l* for L_l = 1 − u̲_lᵀu̲_l*, and W = (L_u + L₀ ln L_u) / κ₀ + L_l (∂W/∂L_u =
      1/κ(L_u)) has Ẇ = −‖Ω‖² / (μ_u κ(L_u)) ≤ 0. W falls without bound only as L_u → 0, the goal; otherwise
      it stays bounded below and the turn ends where Ω = 0. No cycles either way; which starts end at an
      Ω = 0 short of the goal is not proven (for eq 43 alone: the half turns, see :func:`rotation_control`).
    - With translation (observed, not proven): translation moves u̲_l, the term turns the camera towards the
      junction, keeping it in front; the hard-start sweeps in ``docs/comparison/visibility-law.md``.

    Args:
        u, u_star: (..., n, 3) current and desired edge directions.
        u_l, u_l_star: (..., 3) current and desired junction view lines.
        mu_u: gain μ_u > 0 [1/s]; kappa: κ₀ ≥ 0 (0 gives eq 43); gate_deg: θ₀ ≥ 0 [deg].
    """
    weight = centring_weight(rotation_lyapunov(u, u_star), kappa, gate_deg)
    return _gain(mu_u) * (orientation_error(u, u_star).sum(-2) + weight[..., None] * cross(u_l, u_l_star))
