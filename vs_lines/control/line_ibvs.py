"""Baseline: the classical (ρ, θ) line features of Espiau, Chaumette & Rives, as ViSP's ``vpFeatureLine``.

An image line is x cos θ + y sin θ = ρ in normalized coordinates (θ ∈ (−π, π], which keeps the line's
orientation, see :func:`vs_lines.geometry.image_line.rho_theta`). Its interaction matrix needs a plane
A X + B Y + C Z + D = 0 (camera frame, D ≠ 0) containing the 3D line; the law is the pseudo-inverse one,
v = −λ L⁺ (s − s*) (:func:`vs_lines.control.ibvs.ibvs_step`), with L taken at the current, the desired or the
mean features.
"""

from __future__ import annotations

import numpy as np

from vs_lines.control.ibvs import ibvs_step
from vs_lines.geometry.image_line import rho_theta
from vs_lines.geometry.vectors import Array, cross

#: Where an IBVS interaction matrix is taken: at the current, the desired, or the mean of both.
INTERACTION_AT = ("current", "desired", "mean")


def supporting_plane(u: Array, h: Array, depth: Array) -> Array:
    """(A, B, C, D) (..., 4) of the plane through the line and orthogonal to its interpretation plane:
    normal u × h̲ (towards the line's closest point H, Remark 2) and D = −depth, never 0."""
    return np.concatenate([cross(u, h), -np.asarray(depth)[..., None]], axis=-1)


def line_interaction_matrix(rho: Array, theta: Array, plane: Array) -> Array:
    """d/dt (ρ, θ) = L (v, ω) for the camera screw (v, ω); shape (..., 2, 6) (Chaumette 1990, ViSP).

    Args:
        rho, theta: (...) the image line, normalized coordinates.
        plane: (..., 4) a plane (A, B, C, D) containing the 3D line, camera frame, D ≠ 0 [m].
    """
    A, B, C, D = (plane[..., i] for i in range(4))
    c, s = np.cos(theta), np.sin(theta)
    lambda_theta = (A * s - B * c) / D
    lambda_rho = (C + rho * (A * c + B * s)) / D
    zero = np.zeros_like(rho)
    row_rho = [lambda_rho * c, lambda_rho * s, -lambda_rho * rho, (1 + rho**2) * s, -(1 + rho**2) * c, zero]
    row_theta = [lambda_theta * c, lambda_theta * s, -lambda_theta * rho, -rho * c, -rho * s, -np.ones_like(rho)]
    return np.stack([np.stack(row_rho, -1), np.stack(row_theta, -1)], -2)


def wrap_angle(angle: Array) -> Array:
    """Angles wrapped to (−π, π] [rad] (the θ error of ViSP's vpFeatureLine)."""
    wrapped = np.remainder(angle + np.pi, 2 * np.pi) - np.pi
    return np.where(wrapped == -np.pi, np.pi, wrapped)


def line_feature_error(h: Array, h_star: Array) -> Array:
    """s − s* = (ρ − ρ*, θ − θ* wrapped) per line, flattened to (..., 2n)."""
    rho, theta = rho_theta(h)
    rho_star, theta_star = rho_theta(h_star)
    return np.stack([rho - rho_star, wrap_angle(theta - theta_star)], -1).reshape(h.shape[:-2] + (-1,))


def stacked_interaction(h: Array, plane: Array) -> Array:
    """The (..., 2n, 6) interaction matrix of n image lines h̲ (..., n, 3) with their planes (..., n, 4)."""
    rho, theta = rho_theta(h)
    L = line_interaction_matrix(rho, theta, plane)
    return L.reshape(L.shape[:-3] + (-1, 6))


def line_ibvs_control(h: Array, h_star: Array, L: Array, gain: float | Array) -> Array:
    """The classical law v = −λ L⁺ (s − s*): the camera screw (..., 6) [m/s, rad/s].

    Args:
        h, h_star: (..., n, 3) current and desired image lines (unit normals h̲).
        L: (..., 2n, 6) interaction matrix (current, desired or mean: see :func:`stacked_interaction`).
        gain: λ > 0 [1/s].
    """
    return ibvs_step(L, line_feature_error(h, h_star), gain)


def laser_interaction(u_l: Array, k: float | Array) -> Array:
    """d s/dt = L_s (v, ω), (..., 1, 6), for the laser coordinate s [px], to first order (eqs 51–53): the
    junction's distance along its view line u̲_l changes by −u̲_lᵀv for a camera moving at v, and s by k [px/m]
    per metre of the scene's displacement along u̲_l (the paper's sign: a camera step of +δ moves the scene by −δ).
    The spot's motion under rotation and under translation across u̲_l is left out, as eq (53) leaves it out:
    the lines fix those DoF, s only the one they leave free."""
    linear = -np.asarray(k, dtype=float)[..., None] * u_l
    return np.concatenate([linear, np.zeros_like(linear)], -1)[..., None, :]


def line_laser_ibvs_control(h: Array, h_star: Array, s: Array, s_star: Array, L: Array, gain: float | Array) -> Array:
    """(ρ, θ) line IBVS with the laser coordinate as a seventh feature: v = −λ L⁺ (s − s*) over the 2n + 1
    features, L (..., 2n + 1, 6) (:func:`stacked_interaction` over :func:`laser_interaction`). Three concurrent
    lines fix 5 DoF; s fixes the sixth, the depth along u̲_l. A spot not seen (s NaN) contributes no error."""
    laser_error = np.nan_to_num(np.asarray(s, dtype=float) - np.asarray(s_star, dtype=float), nan=0.0)
    error = np.concatenate([line_feature_error(h, h_star), laser_error[..., None]], -1)
    return ibvs_step(L, error, gain)
