"""Self-occlusion from ground truth: does the arm hide the trihedron from its own eye-in-hand camera?

Rays are cast with ``mj_multiRay`` from the camera's optical centre towards the junction and points sampled
along the three seams, against the arm and its tools only (geom group 1, see :mod:`vs_lines.cell.scene`).
A sample is *hidden* when its ray meets an arm geom before reaching it. Only samples in front of the camera
and inside the image count: a seam that has left the image is the field of view's business, not the arm's.
No rendering, a few dozen rays: cheap enough to check every start of a sweep or the frame where a run lost
its features.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from vs_lines.cell.frames import Cell, camera_pose, part_pose
from vs_lines.geometry.camera import in_image, project
from vs_lines.geometry.vectors import Array

#: Only geom group 1 (the arm, the camera body and the laser housing) can hide the part.
ARM_GROUPS = np.array([0, 1, 0, 0, 0, 0], dtype=np.uint8)
#: Samples per seam, from the junction (excluded: it has its own ray) to the seam's far end.
SAMPLES_PER_EDGE = 20
EDGE_NAMES = ("edge x", "edge y", "edge z")
_SURFACE_TOLERANCE = 1e-3  # [m] a hit this close to the sample is the sample itself


class ArmOcclusion(NamedTuple):
    """How much of the trihedron the arm hides from the eye-in-hand camera.

    Attributes:
        hidden: (3,) share of each seam's in-image samples hidden by the arm (0 when none is in the image).
        junction_hidden: the ray to the junction meets the arm first.
        bodies: names of the arm bodies that hide something (e.g. ``ur5/upper_arm_link``), sorted.
    """

    hidden: Array
    junction_hidden: bool
    bodies: tuple[str, ...]

    @property
    def occluded(self) -> bool:
        """The arm hides some of the seams or the junction."""
        return bool(self.junction_hidden or np.any(self.hidden > 0))

    def describe(self) -> str:
        """One line, e.g. ``the arm (ur5/upper_arm_link) hides 100 % of edge x and the junction``; empty when
        nothing is hidden."""
        if not self.occluded:
            return ""
        parts = [f"{100 * share:.0f} % of {name}" for name, share in zip(EDGE_NAMES, self.hidden, strict=True)
                 if share > 0]
        if self.junction_hidden:
            parts.append("the junction")
        listed = ", ".join(parts[:-1]) + " and " + parts[-1] if len(parts) > 1 else parts[0]
        return f"the arm ({', '.join(self.bodies)}) hides {listed}"


def trihedron_samples(cell: Cell, per_edge: int = SAMPLES_PER_EDGE) -> Array:
    """(1 + 3 per_edge, 3) world points [m]: the junction, then ``per_edge`` points along each seam x, y, z."""
    T = part_pose(cell)
    length = cell.config.part.plate_size
    s = np.linspace(length / per_edge, length, per_edge)  # [m] along each seam
    seams = T[:3, 3] + s[None, :, None] * T[:3, :3].T[:, None, :]  # (3, per_edge, 3)
    return np.vstack([T[:3, 3], seams.reshape(-1, 3)])


def hidden_points(cell: Cell, points_world: Array) -> tuple[Array, Array, Array]:
    """For world points (m, 3): in the image (m,), hidden by the arm (m,), and the geom hit (m,) (−1: none)."""
    T = camera_pose(cell)
    centre = T[:3, 3]
    camera = cell.config.camera
    offsets = points_world - centre  # (m, 3) world axes
    in_camera = offsets @ T[:3, :3]  # (m, 3) camera frame
    in_front = in_camera[:, 2] > 1e-9
    with np.errstate(invalid="ignore", divide="ignore"):
        pixels = project(camera.K, in_camera)
    seen = in_front & in_image(pixels, camera.width, camera.height)
    distance = np.linalg.norm(offsets, axis=1)
    directions = np.ascontiguousarray(offsets / distance[:, None])
    geoms = np.full(len(points_world), -1, dtype=np.int32)
    hits = np.zeros(len(points_world))
    mujoco.mj_multiRay(cell.model, cell.data, centre, directions.ravel(), ARM_GROUPS, 1, -1, geoms, hits, None,
                       len(points_world), float(distance.max()))
    hidden = seen & (geoms >= 0) & (hits >= 0) & (hits < distance - _SURFACE_TOLERANCE)
    return seen, hidden, np.where(hidden, geoms, -1)


def arm_occlusion(cell: Cell, per_edge: int = SAMPLES_PER_EDGE) -> ArmOcclusion:
    """What the arm hides of the trihedron at the cell's current state (call after a refresh)."""
    seen, hidden, geoms = hidden_points(cell, trihedron_samples(cell, per_edge))
    seams_seen = seen[1:].reshape(3, per_edge).sum(1)
    seams_hidden = hidden[1:].reshape(3, per_edge).sum(1)
    shares = np.where(seams_seen > 0, seams_hidden / np.maximum(seams_seen, 1), 0.0)
    bodies = sorted({cell.model.body(cell.model.geom_bodyid[g]).name for g in geoms[geoms >= 0]})
    return ArmOcclusion(hidden=shares, junction_hidden=bool(hidden[0]), bodies=tuple(bodies))
