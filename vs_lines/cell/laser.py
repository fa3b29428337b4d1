"""The laser pointer: its ray cast with ``mj_ray`` against the part, fixture and floor (geom group 0), and the
emissive spot marker at the hit point.

The spot is a small sphere placed on the line of sight from the camera to the hit point, 1.5 radii in front
of the surface: it is never buried in an oblique plate, the ray ignores it (group 2), and its image is centred
on the projection of the hit point up to (radius / depth)² ≈ 1e-4 px.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from vs_lines.cell.frames import Cell, camera_pose
from vs_lines.cell.scene import laser_in_camera
from vs_lines.geometry.vectors import Array

#: Only geom group 0 (part, fixture, floor) stops the laser.
RAY_GROUPS = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)
_HIDDEN = np.array([0.0, 0.0, -10.0])  # [m] where the spot waits when the laser hits nothing


class LaserHit(NamedTuple):
    """Where the laser lands, world frame.

    Attributes:
        point: (3,) hit point [m].
        distance: along the ray from the laser origin [m].
        geom: id of the geom hit.
        normal: (3,) unit surface normal at the hit.
    """

    point: Array
    distance: float
    geom: int
    normal: Array


def laser_ray_world(cell: Cell) -> tuple[Array, Array]:
    """The laser's origin [m] and unit direction in the world frame."""
    T = camera_pose(cell)
    origin, direction = laser_in_camera(cell.config)
    return T[:3, :3] @ origin + T[:3, 3], T[:3, :3] @ direction


def cast_laser(cell: Cell) -> LaserHit | None:
    """The laser's hit on the part, fixture or floor, or None when it hits nothing."""
    origin, direction = laser_ray_world(cell)
    geom = np.zeros(1, dtype=np.int32)
    normal = np.zeros(3)
    distance = mujoco.mj_ray(cell.model, cell.data, origin, direction, RAY_GROUPS, 1, -1, geom, normal)
    if distance < 0:
        return None
    return LaserHit(point=origin + distance * direction, distance=float(distance), geom=int(geom[0]),
                    normal=normal)


#: The spot marker floats this many of its radii off the hit, toward the camera (on the hit's view line, so
#: that it is seen whole and its image centred on the hit's).
SPOT_LIFT = 1.5


def update_spot(cell: Cell) -> LaserHit | None:
    """Cast the laser and move the spot marker to its hit (out of sight when it hits nothing)."""
    hit = cast_laser(cell)
    if hit is None:
        position = _HIDDEN
    else:
        sight = camera_pose(cell)[:3, 3] - hit.point
        position = hit.point + SPOT_LIFT * cell.config.laser.spot_radius_m * sight / np.linalg.norm(sight)
    cell.data.mocap_pos[cell.spot_mocap] = position
    cell.data.xpos[cell.spot_body] = position  # what mj_kinematics would compute from mocap_pos
    cell.data.geom_xpos[cell.spot_geom] = position
    return hit
