"""The arm as a recording draws it: the visible geoms of the arm and its tools (geom group 1, :mod:`vs_lines.cell.
scene`) in their bodies' frames, read from the compiled MuJoCo model, and the bodies' poses at the cell's state.

A geom is a mesh (its vertices and triangles, as MuJoCo compiled them: in the geom's frame) or a primitive (box,
cylinder, capsule, sphere, ellipsoid: MuJoCo's ``size``); its pose in its body's frame is ``geom_pos`` and
``geom_quat``; its colour is its material's where it has one."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from vs_lines.cell.frames import Cell
from vs_lines.geometry.vectors import Array

#: The geom group of the arm and its tools (the camera, the laser, the torch).
ARM_GROUP = 1
_KINDS = {mujoco.mjtGeom.mjGEOM_MESH: "mesh", mujoco.mjtGeom.mjGEOM_BOX: "box",
          mujoco.mjtGeom.mjGEOM_CYLINDER: "cylinder", mujoco.mjtGeom.mjGEOM_CAPSULE: "capsule",
          mujoco.mjtGeom.mjGEOM_SPHERE: "sphere", mujoco.mjtGeom.mjGEOM_ELLIPSOID: "ellipsoid"}


@dataclass(frozen=True)
class ArmGeom:
    """One visible geom of the arm: its body's index, its ``kind`` (``mesh``, ``box``, ``cylinder``,
    ``capsule``, ``sphere``, ``ellipsoid``), MuJoCo's ``size`` (3,) [m], its pose in the body's frame
    (``position`` (3,) [m], ``quaternion_xyzw`` (4,)), its colour (4,) RGBA 0–255, and for a mesh its
    ``vertices`` (v, 3) [m, geom frame] and ``triangles`` (t, 3)."""

    body: int
    kind: str
    size: Array
    position: Array
    quaternion_xyzw: Array
    rgba: Array
    vertices: Array | None = None
    triangles: Array | None = None


def arm_geoms(cell: Cell) -> list[ArmGeom]:
    """The arm's visible geoms (group :data:`ARM_GROUP`, not transparent, of a kind a recording draws)."""
    model = cell.model
    geoms = []
    for g in np.flatnonzero(model.geom_group == ARM_GROUP):
        kind = _KINDS.get(mujoco.mjtGeom(model.geom_type[g]))
        material = model.geom_matid[g]
        rgba = model.mat_rgba[material] if material >= 0 else model.geom_rgba[g]
        if kind is None or rgba[3] <= 0.0:
            continue
        w, x, y, z = model.geom_quat[g]
        vertices = triangles = None
        if kind == "mesh":
            mesh = model.geom_dataid[g]
            start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
            vertices = np.array(model.mesh_vert[start:start + count], dtype=np.float32)
            start, count = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
            triangles = np.array(model.mesh_face[start:start + count], dtype=np.uint32)
        geoms.append(ArmGeom(int(model.geom_bodyid[g]), kind, np.array(model.geom_size[g]), np.array(model.geom_pos[g]),
                             np.array([x, y, z, w]), np.round(np.asarray(rgba) * 255).astype(np.uint8), vertices,
                             triangles))
    return geoms


def body_poses(cell: Cell, bodies: Array) -> Array:
    """T_world_body (n, 4, 4) of ``bodies`` (n,) at the cell's current state (after a forward pass)."""
    bodies = np.asarray(bodies, dtype=int)
    T = np.tile(np.eye(4), (len(bodies), 1, 1))
    T[:, :3, :3] = cell.data.xmat[bodies].reshape(-1, 3, 3)
    T[:, :3, 3] = cell.data.xpos[bodies]
    return T
