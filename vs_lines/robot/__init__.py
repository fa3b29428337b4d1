"""The arm in Pinocchio: the UR5 from ``example-robot-data``, the eye-in-hand camera frame, the camera-frame
Jacobian, screw → q̇ by damped least squares within joint limits, and inverse kinematics for camera poses."""

from vs_lines.model.arm import FLANGE_FRAME, UR5_JOINTS, ArmRig, pose, ur5_collision_mesh_dir, ur5_urdf_path
from vs_lines.robot.dls import DlsConfig, ScrewSolution, screw_to_qdot, solve_screw
from vs_lines.robot.errors import RobotError, UnreachableError
from vs_lines.robot.ik import IkConfig, solve_ik
from vs_lines.robot.model import CAMERA_FRAME, RobotModel, camera_jacobian, camera_pose, load_robot, pose_log

__all__ = [
    "CAMERA_FRAME", "FLANGE_FRAME", "UR5_JOINTS", "ArmRig", "DlsConfig", "IkConfig", "RobotError",
    "RobotModel", "ScrewSolution", "UnreachableError", "camera_jacobian", "camera_pose", "load_robot",
    "pose", "pose_log", "screw_to_qdot", "solve_ik", "solve_screw", "ur5_collision_mesh_dir", "ur5_urdf_path",
]
