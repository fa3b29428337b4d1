"""Errors of the robot room: a bad rig description and a camera pose the arm cannot reach."""

from vs_lines.errors import RobotError

__all__ = ["RobotError", "UnreachableError"]


class UnreachableError(RobotError):
    """Inverse kinematics found no joint configuration that puts the camera at the requested pose."""
