"""The MuJoCo welding cell: the arm (the UR5 by default) with its eye-in-hand camera and laser, the trihedron
ship part, rendering, the laser ray, ground truth and self-occlusion. Importing this package sets ``MUJOCO_GL=egl``
and ``LP_NUM_THREADS=1`` unless they are already set: Mesa's CPU rasterizer (llvmpipe) then draws in one thread,
and the other core is free for the vision and the law while the next frame is drawn (rendering ahead) or for
the second sweep worker; its threads, each frame waiting for the slowest, lost up to 3× when the cores were
shared (18 against 6 ms per cycle, measured on this project's 2-core machine)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("LP_NUM_THREADS", "1")

from vs_lines.cell.config import (
    CameraConfig,
    CellConfig,
    LaserConfig,
    PartConfig,
    cell_config_from_mapping,
)
from vs_lines.cell.errors import CellError, RenderBackendError
from vs_lines.cell.frames import Cell, camera_pose, part_pose
from vs_lines.cell.laser import LaserHit, cast_laser, laser_ray_world
from vs_lines.cell.log import route_warnings
from vs_lines.cell.occlusion import ArmOcclusion, arm_occlusion
from vs_lines.cell.render import CellRenderer, camera_intrinsics, make_renderer
from vs_lines.cell.state import (
    apply_joint_velocity,
    joint_positions,
    joint_ranges,
    joint_velocities,
    make_cell,
    move_part,
    set_joint_positions,
)
from vs_lines.cell.truth import EDGE_LENGTH, GroundTruth, ground_truth, trihedron_edges
from vs_lines.cell.views import default_desired_pose, view_of_part

route_warnings()  # MuJoCo's warnings on stderr, never in MUJOCO_LOG.TXT in the user's folder

__all__ = [
    "EDGE_LENGTH", "ArmOcclusion", "CameraConfig", "Cell", "CellConfig", "CellError", "CellRenderer", "GroundTruth",
    "LaserConfig", "LaserHit", "PartConfig", "RenderBackendError", "apply_joint_velocity", "arm_occlusion",
    "camera_intrinsics", "camera_pose", "cast_laser", "cell_config_from_mapping", "default_desired_pose",
    "ground_truth", "joint_positions", "joint_ranges", "joint_velocities", "laser_ray_world", "make_cell",
    "make_renderer", "move_part", "part_pose", "set_joint_positions", "trihedron_edges", "view_of_part",
]
