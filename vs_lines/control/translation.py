"""Control in translation: eqs (34)-(35) and (39) for one line, (45), (47) and (49) for n lines.

Vectors (..., n, 3) in the camera frame; the output V is the paper's relative linear velocity [m/s] (minus the
camera's). The laws are written for Ω = 0, u̲_i = u̲_i* (the cascade of §3.2); the activation schedule
(:mod:`vs_lines.control.activation`) decides when they act.
"""

from __future__ import annotations

import numpy as np

from vs_lines.control.gains import broadcast_gain
from vs_lines.geometry.vectors import Array, cross, dot


def image_error_vector(u: Array, h: Array, h_star: Array) -> Array:
    """Eq (34): e_h = u̲ × (h̲ − h̲*), per line (..., n, 3)."""
    return cross(u, h - h_star)


def unprojected_translation_control(u: Array, h: Array, h_star: Array, mu_h: float | Array) -> Array:
    """Eq (35): V = −μ_h e_h for a single line (..., 1, 3) → (..., 3); moves h̲ on its sphere (Figure 5)."""
    return -broadcast_gain(mu_h) * image_error_vector(u, h, h_star).sum(-2)


def alignment_error(u: Array, h: Array, h_star: Array) -> Array:
    """ε_i = (u̲_i × h̲_i)ᵀ h̲_i*, the component of e_h that translation can correct (after eq 39); (..., n)."""
    return dot(cross(u, h), h_star)


def weighted_translation_control(
    u: Array, h: Array, h_star: Array, mu_h: float | Array, weights: Array | None = None
) -> Array:
    """Eq (45): V = −μ_h Σ_i B_i ε_i h̲_i, shape (..., 3).

    Args:
        u: (..., n, 3) current directions.
        h: (..., n, 3) current image lines (interpretation-plane normals).
        h_star: (..., n, 3) desired image lines.
        mu_h: gain μ_h > 0 [1/s], scalar or (...,).
        weights: the weighting matrices B_i, either scalars b_i (B_i = b_i I₃), shape (..., n), or full
            matrices (..., n, 3, 3). None means B_i = I₃: eq (49) for the orthogonal trihedron (Theorem 3);
            b_i = 1/h_i gives eq (47), which stabilises the stationary points (48) for any configuration.
            Stability condition (46): (Σ B_i ε_i h̲_i)ᵀ(Σ ε_i h̲_i / h_i) > 0.
    """
    epsilon = alignment_error(u, h, h_star)  # (..., n)
    if weights is None:  # B_i = I₃: Σ ε_i h̲_i as one (..., 1, n) @ (..., n, 3) product
        return -broadcast_gain(mu_h) * (epsilon[..., None, :] @ h)[..., 0, :]
    weights = np.asarray(weights, dtype=float)
    terms = epsilon[..., None] * h  # ε_i h̲_i, (..., n, 3)
    terms = (weights @ terms[..., None])[..., 0] if weights.ndim == terms.ndim + 1 else weights[..., None] * terms
    return -broadcast_gain(mu_h) * terms.sum(-2)


def trihedron_translation_control(u: Array, h: Array, h_star: Array, mu_h: float | Array) -> Array:
    """Eq (49) (= eq 54, and eq 39 for n = 1): V = −μ_h Σ_i ε_i h̲_i, independent of the depths.

    Theorem 3: for the orthogonal trihedron, once u̲_i = u̲_i*, L_h = ½ Σ‖h̲_i − h̲_i*‖² strictly decreases
    unless h̲_i = ±h̲_i*, as long as the camera stays in one octant of the trihedron — the paper's domain, too
    large: close to an edge line (a depth h_i small against the distance to the junction) L̇_h > 0 occurs, e.g.
    +0.96 with the desired view from (0.988, 0.081, 0.004) and the camera at (0.026, 0.009, 0.778), 0.035 rad
    from the z edge (part frame). Numerically L̇_h < 0 holds wherever the camera is at least 0.1 rad, seen
    from the junction, from every edge line, desired views next to the plates included
    (``tests/test_theorems.py``).
    """
    return weighted_translation_control(u, h, h_star, mu_h)


def depth_weighted_translation_control(
    u: Array, h: Array, h_star: Array, depth: Array, mu_h: float | Array
) -> Array:
    """Eq (47): V = −μ_h Σ_i ε_i h̲_i / h_i, with depths h_i (..., n) [m] (estimated, e.g. the desired ones)."""
    return weighted_translation_control(u, h, h_star, mu_h, weights=1.0 / np.asarray(depth, dtype=float))
