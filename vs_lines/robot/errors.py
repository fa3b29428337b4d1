"""Errors of the robot room: a bad rig description and a camera pose the arm cannot reach."""

from vs_lines.errors import VsLinesError


class RobotError(VsLinesError, ValueError):
    """The robot description or a robot command is invalid; the message names the value and valid range."""


class UnreachableError(RobotError):
    """Inverse kinematics found no joint configuration that puts the camera at the requested pose."""
