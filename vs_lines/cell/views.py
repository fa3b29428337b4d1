"""Camera poses relative to the part: the default desired view into the trihedron's concave corner."""

from __future__ import annotations

import numpy as np

from vs_lines.cell.config import DEFAULT_VIEW_DISTANCE, CellConfig
from vs_lines.geometry import look_at
from vs_lines.geometry.vectors import Array


def view_of_part(config: CellConfig, distance: float = DEFAULT_VIEW_DISTANCE,
                 view_direction: object = (-1, -1, -1), up: object = (0, 0, 1)) -> Array:
    """T_world_camera of a camera ``distance`` [m] from the junction, looking along ``view_direction`` (part
    frame) at it, with the part-frame direction ``up`` up in the image."""
    T_part_camera = look_at(np.zeros(3), view_direction, up)
    T_part_camera[:3, 3] = -distance * T_part_camera[:3, 2]
    return config.part.T_world_part @ T_part_camera


def default_desired_pose(config: CellConfig) -> Array:
    """T_world_camera (4, 4) of the default desired view: into the corner along (−1, −1, −1), part z up."""
    return view_of_part(config)
