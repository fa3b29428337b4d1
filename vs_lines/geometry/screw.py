"""The one place where the camera's velocity screw and the paper's screw meet.

The paper's eqs (20)-(21) give the motion of a static line *relative to* the camera: u̇ = Ω × u. For a camera
moving with screw (v, ω) (camera frame, linear first, m/s and rad/s) a static line moves as u̇ = −ω × u and
ḣ = −ω × h − v × u. So the paper's (V, Ω) is minus the camera screw. The laws are written as in the paper and
negated here, once; ``tests/test_motion.py`` proves the sign by finite differences of a real camera motion.
"""

from __future__ import annotations

import numpy as np

from vs_lines.geometry.vectors import Array

#: d(V, Ω)/d(v, ω): the Jacobian from the camera screw to the paper's relative screw, shape (6, 6).
PAPER_FROM_CAMERA: Array = -np.eye(6)


def paper_screw(camera_screw: Array) -> tuple[Array, Array]:
    """The paper's relative screw (V, Ω) of a static scene seen from a camera moving with ``camera_screw``.

    Args:
        camera_screw: (..., 6) camera velocity (v, ω) in the camera frame [m/s, rad/s].

    Returns:
        V (..., 3) and Ω (..., 3), the scene's velocity relative to the camera (eqs 20-21).
    """
    relative = -np.asarray(camera_screw, dtype=float)
    return relative[..., :3], relative[..., 3:]


def camera_screw(V: Array, Omega: Array) -> Array:
    """The camera velocity screw (v, ω) that realises the paper's relative screw (V, Ω); shape (..., 6)."""
    return -np.concatenate([V, Omega], axis=-1)
