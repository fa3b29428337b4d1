"""Ground truth read from the simulator: camera pose, the three trihedron edges in the camera frame, the
laser hit.

The trihedron's seams are the part frame's +x, +y, +z axes from the junction (``models/trihedron.xml``), each
oriented outward from the junction, ``[part] plate_size`` long (``EDGE_LENGTH`` by default).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vs_lines import settings
from vs_lines.cell.frames import Cell, camera_pose, part_pose
from vs_lines.cell.laser import LaserHit, cast_laser
from vs_lines.geometry import BinormalizedLine, inverse, transform_points
from vs_lines.geometry.vectors import Array

#: Length of each seam from the junction to the plate's far edge [m], by default (``PartConfig.plate_size``).
EDGE_LENGTH = settings.PLATE_SIZE_M.default


class GroundTruth(NamedTuple):
    """What the camera should see.

    Attributes:
        T_world_camera: (4, 4) camera pose (computer-vision axes) [m].
        T_camera_part: (4, 4) part pose in the camera frame [m].
        edges: the seams along the part's x, y, z, camera frame, oriented outward from the junction.
        junction: (3,) the junction in the camera frame [m].
        edge_ends: (3, 3) the far end of each seam in the camera frame [m].
        laser_hit: where the laser lands (world frame), or None.
        laser_hit_camera: (3,) the hit point in the camera frame [m], or None.
    """

    T_world_camera: Array
    T_camera_part: Array
    edges: tuple[BinormalizedLine, BinormalizedLine, BinormalizedLine]
    junction: Array
    edge_ends: Array
    laser_hit: LaserHit | None
    laser_hit_camera: Array | None


def trihedron_edges(T_camera_part: Array, length: float = EDGE_LENGTH
                    ) -> tuple[Array, Array, tuple[BinormalizedLine, ...]]:
    """Junction (3,), far ends (3, 3) and the three oriented seams ``length`` [m] long, in the frame T_camera_part
    maps into."""
    junction = T_camera_part[:3, 3].copy()
    ends = transform_points(T_camera_part, length * np.eye(3))
    return junction, ends, tuple(BinormalizedLine.from_points(junction, end) for end in ends)


def ground_truth(cell: Cell) -> GroundTruth:
    """The ground truth at the cell's current state."""
    T_world_camera = camera_pose(cell)
    T_camera_world = inverse(T_world_camera)
    T_camera_part = T_camera_world @ part_pose(cell)
    junction, ends, edges = trihedron_edges(T_camera_part, cell.config.part.plate_size)
    hit = cast_laser(cell)
    hit_camera = None if hit is None else transform_points(T_camera_world, hit.point)
    return GroundTruth(T_world_camera=T_world_camera, T_camera_part=T_camera_part, edges=edges,  # type: ignore[arg-type]
                       junction=junction, edge_ends=ends, laser_hit=hit, laser_hit_camera=hit_camera)
