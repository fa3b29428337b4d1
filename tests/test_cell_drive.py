"""Tests of driving the arm in MuJoCo: a constant camera screw is realised; limits scale it, never exceed
it."""

import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.geometry import inverse, look_at, se3_exp, so3_log

READY = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])
XI = np.array([0.03, -0.02, 0.04, 0.10, -0.08, 0.15])  # [m/s, rad/s] camera frame
PERIOD = 0.01  # [s] control period


def servo_screw(cell: vc.Cell, robot: vr.RobotModel, xi: np.ndarray,
                duration: float) -> list[vr.ScrewSolution]:
    """Command the constant camera screw xi for ``duration`` with the closed loop J(q) → q̇ each period."""
    solutions = []
    for _ in range(round(duration / PERIOD)):
        solutions.append(vr.screw_to_qdot(robot, vc.joint_positions(cell), xi))
        vc.apply_joint_velocity(cell, solutions[-1].qdot, PERIOD)
    return solutions


def realisation_errors(T0: np.ndarray, T1: np.ndarray, xi: np.ndarray) -> tuple[float, float]:
    """Relative errors of the measured 1 s motion T0⁻¹T1 against exp(ξ): translation and rotation."""
    measured, expected = inverse(T0) @ T1, se3_exp(xi)
    translation = np.linalg.norm(measured[:3, 3] - expected[:3, 3]) / np.linalg.norm(expected[:3, 3])
    rotation = np.linalg.norm(so3_log(expected[:3, :3].T @ measured[:3, :3])) / np.linalg.norm(xi[3:])
    return float(translation), float(rotation)


@pytest.mark.parametrize(("driving", "tolerance"), [("kinematic", 0.01), ("physics", 0.05)])
def test_constant_screw_is_realised_over_one_second(driving: str, tolerance: float) -> None:
    """From the desired view, 1 s of a constant screw moves the camera by exp(ξ) to 1 % / 5 %."""
    config = vc.CellConfig(driving=driving)  # type: ignore[arg-type]
    cell, robot = vc.make_cell(config), vr.load_robot(config.rig)
    vc.set_joint_positions(cell, vr.solve_ik(robot, vc.default_desired_pose(config), READY))
    T0 = vc.camera_pose(cell)
    solutions = servo_screw(cell, robot, XI, 1.0)
    assert all(s.reasons == () for s in solutions)
    translation, rotation = realisation_errors(T0, vc.camera_pose(cell), XI)
    assert translation < tolerance and rotation < tolerance, (translation, rotation)


def test_screw_towards_a_joint_limit_is_scaled_and_never_crosses_it() -> None:
    """Driving the elbow into its limit physically: it stops inside the margin, the reason is reported and the
    camera never moves faster than commanded."""
    config = vc.CellConfig()
    cell, robot = vc.make_cell(config), vr.load_robot(config.rig)
    q = np.array([0.0, -1.2, robot.upper[2] - 0.15, -1.5, -1.5, 0.0])
    vc.set_joint_positions(cell, q)
    qdot = np.zeros(6)
    qdot[2] = 1.0
    xi = vr.camera_jacobian(robot, q) @ qdot  # a screw that mostly needs the elbow
    speeds, measured = [], []
    for _ in range(50):
        T_before = vc.camera_pose(cell)
        (solution,) = servo_screw(cell, robot, xi, PERIOD)
        speeds.append(np.linalg.norm(solution.realised) / np.linalg.norm(xi))
        moved = vr.pose_log(T_before, vc.camera_pose(cell)) / PERIOD
        measured.append(np.linalg.norm(moved) / np.linalg.norm(xi))
    assert vc.joint_positions(cell)[2] < robot.upper[2] - 0.5 * vr.DlsConfig().position_margin
    assert max(speeds) <= 1.0 + 1e-9 and speeds[-1] < 0.05
    assert max(measured) <= 1.02, max(measured)  # the servo follows the scaled command without overshoot
    assert any("position limit: elbow_joint" in r for r in solution.reasons)


def test_laser_hit_lies_on_the_ray_and_on_a_plate() -> None:
    """At the desired view the laser hits a part plate, on its ray, on the plate's inner face."""
    config = vc.CellConfig()
    cell, robot = vc.make_cell(config), vr.load_robot(config.rig)
    vc.set_joint_positions(cell, vr.solve_ik(robot, vc.default_desired_pose(config), READY))
    hit = vc.cast_laser(cell)
    assert hit is not None and cell.model.geom(hit.geom).name.startswith("part/plate_")
    origin, direction = vc.laser_ray_world(cell)
    np.testing.assert_allclose(hit.point, origin + hit.distance * direction, atol=1e-12)
    p_part = inverse(vc.part_pose(cell)) @ np.append(hit.point, 1.0)
    assert np.min(np.abs(p_part[:3])) < 1e-9 and np.all(p_part[:3] > -1e-9)  # on an inner face x, y or z = 0


def test_arm_at_rest_holds_its_pose_under_gravity() -> None:
    """Physics driving with q̇* = 0 for 1 s: the gravity-compensated arm drifts less than 1e-9 rad."""
    cell = vc.make_cell(vc.CellConfig())
    q = np.array([0.3, -1.2, 1.4, -1.6, -1.5, 0.2])
    vc.set_joint_positions(cell, q)
    vc.apply_joint_velocity(cell, np.zeros(6), 1.0)
    assert np.max(np.abs(vc.joint_positions(cell) - q)) < 1e-9


def test_laser_missing_everything_hides_the_spot() -> None:
    """Looking at the sky the laser hits nothing: no hit in the ground truth, the spot out of sight."""
    config = vc.CellConfig()
    cell, robot = vc.make_cell(config), vr.load_robot(config.rig)
    vc.set_joint_positions(cell, vr.solve_ik(robot, look_at([0.3, 0.1, 0.7], [0, 0, 1], [1, 0, 0]), READY))
    assert vc.camera_pose(cell)[2, 2] > 0.99  # optical axis up
    assert vc.cast_laser(cell) is None and vc.ground_truth(cell).laser_hit is None
    assert np.all(cell.data.geom_xpos[cell.spot_geoms][:, 2] < -1.0)
