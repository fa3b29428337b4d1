"""The live cell (compiled model and its state) and the poses read from it, in computer-vision camera axes."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from vs_lines.cell.config import CellConfig
from vs_lines.cell.scene import CV_FROM_MJ
from vs_lines.geometry.vectors import Array


@dataclass(frozen=True)
class Cell:
    """A compiled cell and its mutable simulation state; build with :func:`make_cell`.

    Attributes:
        config: the configuration it was built from.
        model, data: MuJoCo's model and state (``data`` is mutated by the driving functions).
        qpos_adr, dof_adr: (6,) indices of the arm's joints in qpos and qvel, base to wrist.
        eye_camera: id of the eye-in-hand camera; part_body: id of the part body.
        spot_body, spot_mocap, spot_geoms: body id, mocap index and geom ids (its rings) of the laser spot marker.
    """

    config: CellConfig
    model: mujoco.MjModel
    data: mujoco.MjData
    qpos_adr: Array
    dof_adr: Array
    eye_camera: int
    part_body: int
    spot_body: int
    spot_mocap: int
    spot_geoms: Array


def camera_pose(cell: Cell) -> Array:
    """T_world_camera (4, 4) of the eye-in-hand camera, computer-vision axes."""
    T = np.eye(4)
    T[:3, :3] = cell.data.cam_xmat[cell.eye_camera].reshape(3, 3) @ CV_FROM_MJ
    T[:3, 3] = cell.data.cam_xpos[cell.eye_camera]
    return T


def part_pose(cell: Cell) -> Array:
    """T_world_part (4, 4) of the trihedron's part frame."""
    T = np.eye(4)
    T[:3, :3] = cell.data.xmat[cell.part_body].reshape(3, 3)
    T[:3, 3] = cell.data.xpos[cell.part_body]
    return T
