"""Motion of a line relative to the camera: eqs (20), (21), (26) and (29), in the paper's screw (V, Ω).

All functions broadcast over leading dimensions; vectors are in the camera frame. Use
:func:`vs_lines.geometry.screw.paper_screw` to obtain (V, Ω) from a camera screw.
"""

from __future__ import annotations

import numpy as np

from vs_lines.geometry.screw import paper_screw
from vs_lines.geometry.se3 import so3_exp
from vs_lines.geometry.vectors import Array, cross, dot


def direction_rate(u: Array, Omega: Array) -> Array:
    """Eq (20): u̇ = Ω × u for the unit direction u (..., 3)."""
    return cross(Omega, u)


def moment_rate(u: Array, moment: Array, V: Array, Omega: Array) -> Array:
    """Eq (21): the rate of the Plücker moment h = P × u: Ω × h + V × u."""
    return cross(Omega, moment) + cross(V, u)


def depth_rate(u: Array, h: Array, V: Array) -> Array:
    """Eq (26): ḣ = Vᵀ(u × h) for the depth h (distance of the line to the optical centre) [m/s]."""
    return dot(V, cross(u, h))


def normal_rate(u: Array, h: Array, depth: Array, V: Array, Omega: Array) -> Array:
    """Eq (29): the line motion field, rate of the unit normal h of the interpretation plane.

    ḣ = Ω × h − (Vᵀh / depth) (u × h), with depth (...,) in metres.
    """
    return cross(Omega, h) - (dot(V, h) / depth)[..., None] * cross(u, h)


def propagate_directions(u: Array, camera_screw: Array, dt: float) -> Array:
    """Eq (20) integrated over ``dt`` [s] for a static scene: the directions (..., n, 3) seen after the camera
    turned at ω (the angular part of ``camera_screw`` (..., 6)): u(t + dt) = exp([Ω]× dt) u(t) with the paper's
    Ω = −ω (:func:`~vs_lines.geometry.screw.paper_screw`)."""
    _, Omega = paper_screw(camera_screw)
    R = so3_exp(Omega * dt)  # (..., 3, 3)
    return u @ np.swapaxes(R, -1, -2)
