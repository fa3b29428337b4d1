"""The laser pointer: its ray cast with ``mj_ray`` against the part, fixture and floor (geom group 0), and the
emissive spot marker at the hit point.

The spot is drawn as a laser beam's Gaussian profile, concentric emissive discs facing the camera
(:mod:`vs_lines.cell.spot_marker`), so the brightness falls to a faint rim in many steps. A hard-edged spot (a
single disc or sphere) changes its image only when its rim crosses one of the renderer's samples: measured
along the junction's line of sight, its centroid stood still over 0.3 mm of camera motion and then jumped,
0.009 px of spread (0.11 mm of depth at k = 83 px/m); the ringed profile spreads those steps over every ring.

The stack floats on the line of sight from the camera to the hit point, 1.5 outer radii in front of the
surface: it is never buried in an oblique plate, the ray ignores it (group 2), and a disc facing the camera
images as a sphere does (the same cone of view lines), centred on the projection of the hit point up to
(radius / depth)² ≈ 1e-4 px.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from vs_lines.cell.frames import Cell, camera_pose
from vs_lines.cell.scene import laser_in_camera
from vs_lines.cell.spot_marker import SPOT_LIFT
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


def _facing(sight: Array) -> Array:
    """A rotation (3, 3) whose z axis is the unit ``sight`` (the discs' normal, toward the camera)."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(sight[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, sight)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(sight, x), sight])


def update_spot(cell: Cell) -> LaserHit | None:
    """Cast the laser and move the spot marker to its hit (out of sight when it hits nothing)."""
    hit = cast_laser(cell)
    if hit is None:
        position, rotation = _HIDDEN, np.eye(3)
    else:
        sight = camera_pose(cell)[:3, 3] - hit.point
        sight /= np.linalg.norm(sight)
        position = hit.point + SPOT_LIFT * cell.config.laser.spot_radius_m * sight
        rotation = _facing(sight)
    cell.data.mocap_pos[cell.spot_mocap] = position
    mujoco.mju_mat2Quat(cell.data.mocap_quat[cell.spot_mocap], rotation.ravel())
    # what mj_kinematics would compute from the mocap pose, for the body and its ring geoms
    cell.data.xpos[cell.spot_body] = position
    cell.data.xmat[cell.spot_body] = rotation.ravel()
    geoms = cell.spot_geoms
    cell.data.geom_xpos[geoms] = position + cell.model.geom_pos[geoms] @ rotation.T
    cell.data.geom_xmat[geoms] = rotation.ravel()
    return hit
