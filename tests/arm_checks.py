"""Checks every arm model must pass, shared by the tests of the named arms (test_robot_arms.py) and of an MJCF
arm (test_robot_mjcf.py): configurations inside the limits, the camera Jacobian against finite differences,
inverse kinematics round trips."""

from __future__ import annotations

import numpy as np

from vs_lines import robot as vr
from vs_lines.geometry import pose_error


def random_q(robot: vr.RobotModel, rng: np.random.Generator, count: int) -> np.ndarray:
    """Configurations drawn inside the joint ranges (those wider than ±π clipped to ±π) [rad]."""
    return rng.uniform(np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi), size=(count, robot.nq))


def check_jacobian_by_finite_differences(robot: vr.RobotModel, seed: int = 7, count: int = 10) -> None:
    """J q̇ equals the camera's body twist log(T(q)⁻¹ T(q + ε q̇))/ε at seeded configurations."""
    rng = np.random.default_rng(seed)
    eps = 1e-6
    for q in random_q(robot, rng, count):
        qdot = rng.normal(size=robot.nq)
        twist = vr.pose_log(vr.camera_pose(robot, q), vr.camera_pose(robot, q + eps * qdot))
        assert vr.camera_jacobian(robot, q).shape == (6, robot.nq)
        np.testing.assert_allclose(vr.camera_jacobian(robot, q) @ qdot, twist / eps, atol=1e-5 * np.abs(qdot).sum())


def check_ik_round_trip(robot: vr.RobotModel, seed: int = 11, count: int = 5) -> None:
    """For poses made by forward kinematics, IK from the ready posture finds a q inside the limits with the same
    camera pose to 1e-9 m and rad."""
    for q_true in random_q(robot, np.random.default_rng(seed), count):
        target = vr.camera_pose(robot, q_true)
        q = vr.solve_ik(robot, target, robot.ready_q)
        translation, rotation = pose_error(vr.camera_pose(robot, q), target)
        assert translation < 1e-9 and rotation < 1e-9
        assert np.all(q >= robot.lower) and np.all(q <= robot.upper)
