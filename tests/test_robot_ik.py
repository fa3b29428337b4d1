"""Tests of inverse kinematics for camera poses."""

import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.geometry import look_at, pose_error

READY = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])


@pytest.fixture(scope="module")
def robot() -> vr.RobotModel:
    return vr.load_robot()


def test_ik_reaches_the_default_desired_view(robot: vr.RobotModel) -> None:
    """IK puts the camera at the default desired pose to 1e-9 m and 1e-9 rad, inside the joint limits."""
    target = vc.default_desired_pose(vc.CellConfig())
    q = vr.solve_ik(robot, target, READY)
    translation, rotation = pose_error(vr.camera_pose(robot, q), target)
    assert translation < 1e-9 and rotation < 1e-9
    assert np.all(q >= robot.lower) and np.all(q <= robot.upper)


def test_ik_recovers_random_reachable_poses(robot: vr.RobotModel) -> None:
    """For poses made by forward kinematics of seeded random q, IK finds a q with the same camera pose."""
    rng = np.random.default_rng(11)
    for _ in range(10):
        target = vr.camera_pose(robot, rng.uniform(-np.pi, np.pi, 6))
        q = vr.solve_ik(robot, target, READY)
        translation, rotation = pose_error(vr.camera_pose(robot, q), target)
        assert translation < 1e-9 and rotation < 1e-9


def test_unreachable_pose_raises_a_clear_error(robot: vr.RobotModel) -> None:
    """A camera pose 1.5 m from the shoulder raises UnreachableError saying how far it is and the reach."""
    target = look_at([1.5, 0.0, 0.3], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    with pytest.raises(vr.UnreachableError, match=r"out of reach: it is 1\.5\d\d m from the UR5 shoulder"):
        vr.solve_ik(robot, target, READY, vr.IkConfig(restarts=5))
