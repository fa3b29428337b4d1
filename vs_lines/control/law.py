"""The paper's complete law for the trihedron with the laser: Ω (43), V = V_h (49 or 47) + V_l (53).

Output: the camera velocity screw (v, ω) in the camera frame [m/s, rad/s], obtained from the paper's relative
screw (V, Ω) at the one place that converts them (:func:`vs_lines.geometry.screw.camera_screw`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vs_lines.control.depth import depth_control
from vs_lines.control.gains import Gains, broadcast_gain
from vs_lines.control.rotation import rotation_control
from vs_lines.control.translation import depth_weighted_translation_control, trihedron_translation_control
from vs_lines.geometry.features import LineFeatures
from vs_lines.geometry.screw import camera_screw
from vs_lines.geometry.vectors import Array


class PluckerCommand(NamedTuple):
    """One evaluation of the law: the camera screw and its parts in the paper's relative screw."""

    screw: Array  #: (..., 6) camera velocity (v, ω), camera frame [m/s, rad/s]
    Omega: Array  #: (..., 3) eq (43) [rad/s]
    V_h: Array  #: (..., 3) eq (49) or (47), weighted by the schedule [m/s]
    V_l: Array  #: (..., 3) eq (53), weighted by the schedule [m/s]


def plucker_law(
    current: LineFeatures,
    desired: LineFeatures,
    gains: Gains,
    k: float | Array,
    weights: tuple[Array | float, Array | float] = (1.0, 1.0),
    depths: Array | None = None,
) -> PluckerCommand:
    """Ω = μ_u Σ u̲_i × u̲_i*, V = w_h V_h + w_l V_l, returned as the camera screw.

    Args:
        current: the measured features (batch dimensions broadcast).
        desired: the taught features (the same n lines).
        gains: μ_u, μ_h, μ_l [1/s].
        k: the identified laser constant of eq (51) [px/m] (see :func:`~vs_lines.control.depth.identify_depth_gain`).
        weights: (w_h, w_l) from the activation schedule, scalars or (...,). V_l is only evaluated where
            w_l ≠ 0, so line sets without a junction (NaN u̲_l) must keep w_l = 0.
        depths: None for the depth-free trihedron law (49); estimated depths h_i (..., n) [m] for eq (47),
            the law for general line configurations.
    """
    Omega = rotation_control(current.u, desired.u, gains.mu_u)
    if depths is None:
        V_h = trihedron_translation_control(current.u, current.h, desired.h, gains.mu_h)
    else:
        V_h = depth_weighted_translation_control(current.u, current.h, desired.h, depths, gains.mu_h)
    w_h, w_l = broadcast_gain(weights[0]), broadcast_gain(weights[1])
    V_h = w_h * V_h
    if _acts(w_l):
        V_l = w_l * depth_control(current.laser, desired.laser, current.junction, gains.mu_l, k)
    else:
        V_l = np.zeros_like(V_h)
    return PluckerCommand(camera_screw(V_h + V_l, Omega), Omega, V_h, V_l)


def _acts(weight: Array | float) -> bool:
    """True where a schedule weight is non-zero for some run (``np.any`` costs 3 µs on a float)."""
    return bool(weight.any()) if isinstance(weight, np.ndarray) else weight != 0
