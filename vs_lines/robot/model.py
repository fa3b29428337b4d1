"""The Pinocchio model of the arm with the camera frame, its pose and its Jacobian in the camera frame.

Notation: q (n,) joint positions [rad] (n = 6 for a UR, 7 for the Panda); q̇ (n,) [rad/s]; the camera screw
ξ = (v, ω) (6,) is the body twist of the camera expressed in the camera frame (computer-vision axes), linear
first [m/s, rad/s]; ξ = J(q) q̇.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from vs_lines.arm import ArmRig
from vs_lines.geometry import inverse
from vs_lines.geometry.vectors import Array
from vs_lines.robot.errors import RobotError

CAMERA_FRAME = "camera"


@dataclass(frozen=True)
class RobotModel:
    """A Pinocchio model and its workspace; build with :func:`load_robot`.

    Attributes:
        model: the ``pinocchio.Model`` with an extra operational frame ``camera``.
        data: its ``pinocchio.Data`` (scratch memory, mutated by every query).
        rig: the arm's description (URDF, joints, flange frame), base pose and camera mount.
        camera_frame: index of the camera frame in ``model.frames``.
        lower, upper: (n,) joint position limits [rad]; velocity_limit: (n,) [rad/s], from the URDF.
    """

    model: pin.Model
    data: pin.Data
    rig: ArmRig
    camera_frame: int
    lower: Array
    upper: Array
    velocity_limit: Array

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of q's entries, base to wrist."""
        return self.rig.joints

    @property
    def nq(self) -> int:
        """Number of joints."""
        return int(self.model.nq)


    @property
    def ready_q(self) -> Array:
        """The configuration inverse kinematics starts from [rad]."""
        return self.rig.ready_q


def load_robot(rig: ArmRig | None = None) -> RobotModel:
    """The rig's arm (default the UR5 of ``example-robot-data``), from the same URDF text as the cell
    (``rig.chain.text``: off-chain joints locked), with a camera frame placed by ``rig.T_flange_camera``."""
    rig = rig or ArmRig()
    model = pin.buildModelFromXML(rig.chain.text)
    names = tuple(model.names[1:])
    if names != rig.joints:
        raise RobotError(f"the {rig.name} model: expected the joints {rig.joints}, Pinocchio read {names}")
    flange = model.getFrameId(rig.flange_frame)
    parent = model.frames[flange]
    placement = parent.placement * pin.SE3(rig.T_flange_camera.copy())
    frame = pin.Frame(CAMERA_FRAME, parent.parentJoint, flange, placement, pin.FrameType.OP_FRAME)
    camera_frame = model.addFrame(frame)
    return RobotModel(model=model, data=model.createData(), rig=rig, camera_frame=camera_frame,
                      lower=model.lowerPositionLimit.copy(), upper=model.upperPositionLimit.copy(),
                      velocity_limit=model.velocityLimit.copy())


def _check_q(robot: RobotModel, q: object) -> Array:
    config = np.asarray(q, dtype=float)
    if config.shape != (robot.nq,):
        raise RobotError(f"q must have shape ({robot.nq},) [rad], got {config.shape}")
    return config


def camera_pose(robot: RobotModel, q: object) -> Array:
    """T_world_camera (4, 4) at joint positions q [rad]: base pose times Pinocchio's forward kinematics."""
    config = _check_q(robot, q)
    pin.framesForwardKinematics(robot.model, robot.data, config)
    return robot.rig.T_world_base @ robot.data.oMf[robot.camera_frame].homogeneous


def camera_jacobian(robot: RobotModel, q: object) -> Array:
    """J (6, n) with ξ = J q̇: the camera's body twist (v, ω) in the camera frame, linear rows first."""
    config = _check_q(robot, q)
    return pin.computeFrameJacobian(robot.model, robot.data, config, robot.camera_frame, pin.LOCAL)


def pose_log(T_from: Array, T_to: Array) -> Array:
    """The body screw (v, ω) (6,) that moves T_from onto T_to in 1 s: log(T_from⁻¹ T_to) [m, rad]."""
    return np.asarray(pin.log6(pin.SE3(inverse(T_from) @ T_to)).vector)
