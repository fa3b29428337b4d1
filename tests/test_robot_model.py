"""Tests of the Pinocchio model: URDF location, camera pose against MuJoCo, camera Jacobian."""

import numpy as np
import pinocchio as pin
import pytest

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.geometry import so3_log


@pytest.fixture(scope="module")
def robot() -> vr.RobotModel:
    return vr.load_robot()


def test_urdf_found_in_installed_package() -> None:
    """The UR5 URDF and its STL meshes are found in the installed example-robot-data package."""
    assert vr.ur5_urdf_path().is_file()
    assert (vr.ur5_collision_mesh_dir() / "wrist3.stl").is_file()


def test_mujoco_and_pinocchio_camera_poses_agree() -> None:
    """Over 1000 seeded random configurations the two camera poses agree to 1e-9 m and 1e-9 rad."""
    rng = np.random.default_rng(3)
    rig = vr.ArmRig(T_world_base=vr.pose([0.1, -0.2, 0.05], so3_rotation([0.0, 0.0, 0.5])),
                    T_flange_camera=vr.pose([0.01, -0.02, 0.05], so3_rotation([0.1, -0.2, 0.3])))
    cell = vc.make_cell(vc.CellConfig(rig=rig))
    robot = vr.load_robot(rig)
    errors = []
    for q in rng.uniform(robot.lower, robot.upper, size=(1000, 6)):
        vc.set_joint_positions(cell, q)
        T_mj, T_pin = vc.camera_pose(cell), vr.camera_pose(robot, q)
        errors.append((np.linalg.norm(T_mj[:3, 3] - T_pin[:3, 3]),
                       np.linalg.norm(so3_log(T_pin[:3, :3].T @ T_mj[:3, :3]))))
    worst = np.max(errors, axis=0)
    assert worst[0] < 1e-9 and worst[1] < 1e-9, worst


def so3_rotation(rotation_vector: list[float]) -> np.ndarray:
    return pin.exp3(np.array(rotation_vector))


def test_camera_jacobian_matches_finite_differences(robot: vr.RobotModel) -> None:
    """J q̇ equals the camera's body twist log(T(q)⁻¹ T(q + ε q̇))/ε to 1e-6 at seeded configurations."""
    rng = np.random.default_rng(7)
    eps = 1e-6
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        qdot = rng.normal(size=6)
        q_next = pin.integrate(robot.model, q, eps * qdot)
        twist = vr.pose_log(vr.camera_pose(robot, q), vr.camera_pose(robot, q_next))
        np.testing.assert_allclose(vr.camera_jacobian(robot, q) @ qdot, twist / eps,
                                   atol=1e-5 * np.abs(qdot).sum())


def test_camera_axes_follow_the_mount(robot: vr.RobotModel) -> None:
    """The camera's optical axis (z) is the flange z axis and its centre 4 cm along it, by default."""
    q = np.array([0.3, -1.2, 1.4, -1.6, -1.5, 0.2])
    pin.framesForwardKinematics(robot.model, robot.data, q)
    T_flange = robot.data.oMf[robot.model.getFrameId("tool0")].homogeneous
    T_camera = vr.camera_pose(robot, q)
    np.testing.assert_allclose(T_camera[:3, 2], T_flange[:3, 2], atol=1e-12)
    np.testing.assert_allclose(T_camera[:3, 3], T_flange[:3, 3] + 0.04 * T_flange[:3, 2], atol=1e-12)


def test_bad_joint_vector_is_rejected(robot: vr.RobotModel) -> None:
    """A q of the wrong shape raises RobotError naming the expected shape."""
    with pytest.raises(vr.RobotError, match=r"shape \(6,\)"):
        vr.camera_pose(robot, np.zeros(5))
