"""Random trihedron views for the theorem checks."""

from __future__ import annotations

import numpy as np

from vs_lines.geometry import look_at, make_pose, so3_exp


def octant_view(rng: np.random.Generator, margin: float = 0.1) -> np.ndarray:
    """A camera pose T_part_camera inside the positive octant, looking roughly at the junction."""
    eye = rng.uniform(margin, 1.0, size=3)
    target = rng.uniform(-0.1, 0.1, size=3)
    up = np.array([0.0, 0.0, 1.0]) + rng.normal(scale=0.3, size=3)
    T = look_at(eye, target - eye, up)
    return T @ make_pose(so3_exp(rng.normal(scale=0.2, size=3)), np.zeros(3))


def moved_in_octant(rng: np.random.Generator, T: np.ndarray, margin: float = 0.1) -> np.ndarray:
    """The same camera orientation at another position inside the positive octant."""
    moved = T.copy()
    moved[:3, 3] = rng.uniform(margin, 1.0, size=3)
    return moved
