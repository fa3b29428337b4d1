"""The arm in a recording's 3D view: its visible geoms logged once in their bodies' frames, and the bodies'
poses each cycle (part frame, the recording's world). The geoms are :class:`vs_lines.cell.arm_view.ArmGeom`s,
plain values read from the model by the cell: this module knows rerun, not MuJoCo."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np
import rerun as rr

from vs_lines.geometry.vectors import Array
from vs_lines.record import paths

if TYPE_CHECKING:  # the type only: this module knows rerun, not MuJoCo
    from vs_lines.cell.arm_view import ArmGeom


def _shape(geom: ArmGeom) -> Any:
    """The rerun archetype of one geom, in the geom's own frame (MuJoCo's sizes: half-extents, radius and
    half-length)."""
    size, rgba = geom.size, [geom.rgba]
    if geom.kind == "mesh" and geom.vertices is not None:
        return rr.Mesh3D(vertex_positions=geom.vertices, triangle_indices=geom.triangles, albedo_factor=geom.rgba)
    if geom.kind == "box":
        return rr.Boxes3D(half_sizes=[size], colors=rgba, fill_mode="solid")
    if geom.kind == "cylinder":
        return rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=rgba, fill_mode="solid")
    if geom.kind == "capsule":  # rerun's capsule starts at its translation and runs along +z
        return rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], translations=[[0.0, 0.0, -size[1]]],
                             colors=rgba, fill_mode="solid")
    half = [size[0]] * 3 if geom.kind == "sphere" else size
    return rr.Ellipsoids3D(half_sizes=[half], colors=rgba, fill_mode="solid")


def log_arm(stream: rr.RecordingStream, geoms: Iterable[ArmGeom]) -> None:
    """Each geom, static, under its body's entity (``world/arm/<body>/<i>``), placed in the body's frame."""
    for i, geom in enumerate(geoms):
        path = f"{paths.ARM}/{geom.body}/{i}"
        pose = rr.Transform3D(translation=geom.position, quaternion=rr.Quaternion(xyzw=geom.quaternion_xyzw))
        stream.log(path, pose, static=True)
        stream.log(path, _shape(geom), static=True)


def log_arm_pose(stream: rr.RecordingStream, bodies: Array, T_part_bodies: Array) -> None:
    """The arm's bodies (n,) at T_part_body (n, 4, 4), at the stream's current time."""
    for body, T in zip(np.asarray(bodies).tolist(), T_part_bodies, strict=True):
        stream.log(f"{paths.ARM}/{body}", rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]))
