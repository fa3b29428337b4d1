"""The live cell (compiled model + data) and its joint state: reading poses, setting q, driving by q̇.

Driving (``CellConfig.driving``):

- ``physics``: the velocity servos of :mod:`vs_lines.cell.scene` drive each joint towards the command q̇*
  (torque kv (q̇* − q̇), gravity compensated), and ``mj_step`` integrates the dynamics;
- ``kinematic``: q ← q + q̇* Δt exactly, no dynamics, stopped at the joint ranges like the physical joints.

After every change the positions, cameras and the laser spot are refreshed, so poses, ground truth and images
always describe the current q.
"""

from __future__ import annotations

import mujoco
import numpy as np

from vs_lines.cell.config import CellConfig
from vs_lines.cell.errors import CellError
from vs_lines.cell.frames import Cell
from vs_lines.cell.laser import update_spot
from vs_lines.cell.scene import EYE_CAMERA, PART_BODY, SPOT_BODY, build_model, robot_prefix
from vs_lines.geometry.vectors import Array


def make_cell(config: CellConfig | None = None) -> Cell:
    """Compile the cell and place the arm at rest at q = 0 (clipped into the joint ranges)."""
    config = config or CellConfig()
    model = build_model(config)
    joints = [model.joint(robot_prefix(config) + name) for name in config.rig.joints]
    cell = Cell(config=config, model=model, data=mujoco.MjData(model),
                qpos_adr=np.array([j.qposadr[0] for j in joints]),
                dof_adr=np.array([j.dofadr[0] for j in joints]),
                eye_camera=model.camera(EYE_CAMERA).id, part_body=model.body(PART_BODY).id,
                spot_body=model.body(SPOT_BODY).id,
                spot_mocap=int(model.body(SPOT_BODY).mocapid[0]),
                spot_geoms=_body_geoms(model, SPOT_BODY))
    set_joint_positions(cell, np.clip(np.zeros(len(joints)), *joint_ranges(cell)))
    return cell


def _body_geoms(model: mujoco.MjModel, name: str) -> Array:
    """The ids of a body's geoms."""
    body = model.body(name)
    return np.arange(body.geomadr[0], body.geomadr[0] + body.geomnum[0])


def _check(cell: Cell, values: object, name: str, unit: str) -> Array:
    array = np.asarray(values, dtype=float)
    if array.shape != (len(cell.qpos_adr),) or not np.all(np.isfinite(array)):
        raise CellError(f"{name} must be {len(cell.qpos_adr)} finite numbers [{unit}], got {values!r}")
    return array


def refresh(cell: Cell) -> None:
    """Recompute positions and cameras for the current qpos, then recast the laser and move its spot."""
    mujoco.mj_kinematics(cell.model, cell.data)
    mujoco.mj_camlight(cell.model, cell.data)
    update_spot(cell)


def joint_ranges(cell: Cell) -> tuple[Array, Array]:
    """Lower and upper joint position limits (n,) each [rad], from the URDF."""
    lower, upper = cell.model.jnt_range[cell.model.dof_jntid[cell.dof_adr]].T
    return lower, upper


def set_joint_positions(cell: Cell, q: object) -> None:
    """Put the arm at q [rad] at rest (q̇ = 0, no command)."""
    config = _check(cell, q, "q", "rad")
    lower, upper = joint_ranges(cell)
    if np.any(config < lower) or np.any(config > upper):
        raise CellError(f"q {np.round(config, 4).tolist()} rad is outside the joint ranges "
                        f"[{np.round(lower, 4).tolist()}, {np.round(upper, 4).tolist()}]")
    cell.data.qpos[cell.qpos_adr] = config
    cell.data.qvel[:] = 0.0
    cell.data.ctrl[:] = 0.0
    mujoco.mj_forward(cell.model, cell.data)
    refresh(cell)


def move_part(cell: Cell, T_world_part: Array) -> None:
    """Put the part (its frame, with everything attached to it) at ``T_world_part`` (4, 4) [m], as a part that
    was not placed where the cell's description says; the arm, the table and the clutter stay."""
    parent = int(cell.model.body_parentid[cell.part_body])
    T_world_parent = np.eye(4)
    if parent != 0:
        T_world_parent[:3, :3] = cell.data.xmat[parent].reshape(3, 3)
        T_world_parent[:3, 3] = cell.data.xpos[parent]
    T_parent_part = np.linalg.inv(T_world_parent) @ np.asarray(T_world_part, dtype=float)
    quaternion = np.empty(4)
    mujoco.mju_mat2Quat(quaternion, T_parent_part[:3, :3].reshape(-1))
    cell.model.body_pos[cell.part_body] = T_parent_part[:3, 3]
    cell.model.body_quat[cell.part_body] = quaternion
    refresh(cell)


def joint_positions(cell: Cell) -> Array:
    """q (n,) [rad]."""
    return cell.data.qpos[cell.qpos_adr].copy()


def joint_velocities(cell: Cell) -> Array:
    """q̇ (n,) [rad/s]."""
    return cell.data.qvel[cell.dof_adr].copy()


def apply_joint_velocity(cell: Cell, qdot: object, duration: float) -> None:
    """Drive the arm with the joint-velocity command q̇* [rad/s] for ``duration`` [s] (a whole number of time
    steps, at least one), physically or kinematically as configured, then refresh."""
    command = _check(cell, qdot, "qdot", "rad/s")
    steps = max(1, round(duration / cell.model.opt.timestep))
    if cell.config.driving == "kinematic":
        q = cell.data.qpos[cell.qpos_adr] + command * steps * cell.model.opt.timestep
        cell.data.qpos[cell.qpos_adr] = np.clip(q, *joint_ranges(cell))
        cell.data.qvel[cell.dof_adr] = command
        cell.data.time += steps * cell.model.opt.timestep
    else:
        cell.data.ctrl[:] = command
        mujoco.mj_step(cell.model, cell.data, nstep=steps)
    refresh(cell)


