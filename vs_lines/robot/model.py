"""The Pinocchio model of the arm with the camera frame, its pose and its Jacobian in the camera frame.

Notation: q (n,) joint positions [rad] (n = 6 for a UR, 7 for the Panda); q̇ (n,) [rad/s]; the camera screw
ξ = (v, ω) (6,) is the body twist of the camera expressed in the camera frame (computer-vision axes), linear
first [m/s, rad/s]; ξ = J(q) q̇.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from vs_lines.geometry import inverse
from vs_lines.geometry.vectors import Array
from vs_lines.model.arm import ArmRig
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
        lower, upper: (n,) joint position limits [rad], from the model file as Pinocchio reads it;
            velocity_limit: (n,) [rad/s], the rig's (the file's, or ``[robot] velocity_limit``).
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
    """The rig's arm (default the UR5 of ``example-robot-data``), from the same URDF or MJCF text as the cell
    (``rig.chain.text``: off-chain joints locked), with a camera frame placed by ``rig.T_flange_camera`` on the
    flange frame (a URDF link, an MJCF body or site: Pinocchio makes a frame of each)."""
    rig = rig or ArmRig()
    model = _build_model(rig.chain.text, rig.chain.format)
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
                      velocity_limit=np.array(rig.velocity_limit))


def _build_model(text: str, language: str) -> pin.Model:
    """Pinocchio's model of a URDF or an MJCF text (its MJCF parser reads files only: through a temporary one;
    the text's asset paths are absolute)."""
    if language == "urdf":
        return pin.buildModelFromXML(text)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "arm.xml"
        path.write_text(text)
        return pin.buildModelFromMJCF(str(path))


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
