"""Tests of the arms other than the UR5 (``[robot] model``): the same URDF in MuJoCo and Pinocchio, Jacobians
against finite differences, inverse kinematics round trips, the redundant Panda's null-space posture term,
limits and reach read from the model, the base placed for a short arm, and clear errors for bad names."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from arm_checks import check_ik_round_trip, check_jacobian_by_finite_differences, random_q

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.config import PLACEMENT_SHARE, default_view_eye, placed_base
from vs_lines.cli import main
from vs_lines.config.scenario import load_scenario
from vs_lines.geometry import pose_error, so3_log
from vs_lines.loop.setups import cell_config, cell_loop

ARMS = ("ur3", "ur10", "panda")
TRANSLATION = Path(load_scenario("translation").source)


@pytest.fixture(scope="module", params=ARMS)
def robot(request: pytest.FixtureRequest) -> vr.RobotModel:
    return vr.load_robot(vr.ArmRig(model=request.param))


def test_the_panda_moves_its_seven_arm_joints_only() -> None:
    """The Panda's fingers are locked: q has its seven arm joints in Pinocchio and in the cell, none a finger."""
    rig = vr.ArmRig(model="panda")
    robot, cell = vr.load_robot(rig), vc.make_cell(vc.CellConfig(rig=rig))
    assert rig.joints == tuple(f"panda_joint{i}" for i in range(1, 8)) and robot.nq == 7
    assert cell.model.nq == 7 and cell.model.nu == 7
    assert rig.flange_frame == "panda_hand_tcp"


@pytest.mark.parametrize("model", ["ur10", "panda"])
def test_mujoco_and_pinocchio_agree_on_the_camera(model: str) -> None:
    """Over 200 seeded configurations the cell's and Pinocchio's camera poses agree to 1e-9 m and rad."""
    rig = vr.ArmRig(model=model, T_world_base=vr.pose([0.05, -0.1, 0.0], pin.exp3(np.array([0.0, 0.0, 0.3]))))
    cell, robot = vc.make_cell(vc.CellConfig(rig=rig)), vr.load_robot(rig)
    errors = []
    for q in random_q(robot, np.random.default_rng(5), 200):
        vc.set_joint_positions(cell, q)
        T_mj, T_pin = vc.camera_pose(cell), vr.camera_pose(robot, q)
        errors.append((np.linalg.norm(T_mj[:3, 3] - T_pin[:3, 3]),
                       np.linalg.norm(so3_log(T_pin[:3, :3].T @ T_mj[:3, :3]))))
    assert np.max(errors) < 1e-9


def test_camera_jacobian_matches_finite_differences(robot: vr.RobotModel) -> None:
    """J q̇ equals the camera's body twist log(T(q)⁻¹ T(q + ε q̇))/ε at seeded configurations."""
    check_jacobian_by_finite_differences(robot)


def test_ik_round_trip(robot: vr.RobotModel) -> None:
    """For poses made by forward kinematics, IK from the ready posture finds q, inside the limits, with the same
    camera pose to 1e-9 m and rad."""
    check_ik_round_trip(robot)


def test_limits_are_the_urdfs(robot: vr.RobotModel) -> None:
    """Position and velocity limits are those of the URDF's <limit> tags of the arm's joints."""
    root = ET.parse(robot.rig.urdf_path()).getroot()
    limits = {j.get("name"): j.find("limit") for j in root.findall("joint")}
    for i, name in enumerate(robot.joint_names):
        limit = limits[name]
        assert robot.velocity_limit[i] == float(limit.get("velocity"))
        assert (robot.lower[i], robot.upper[i]) == (float(limit.get("lower")), float(limit.get("upper")))


def test_reach_bounds_the_flange_and_is_not_vacuous(robot: vr.RobotModel) -> None:
    """No configuration puts the flange farther from the shoulder (second joint) than reach_m; some come
    within 25 % of it."""
    flange = robot.model.getFrameId(robot.rig.flange_frame)
    distances = []
    for q in random_q(robot, np.random.default_rng(2), 3000):
        pin.framesForwardKinematics(robot.model, robot.data, q)
        distances.append(np.linalg.norm(robot.data.oMf[flange].translation - robot.data.oMi[2].translation))
    assert max(distances) <= robot.rig.reach_m
    assert max(distances) > 0.75 * robot.rig.reach_m


def test_null_space_term_leaves_the_camera_still() -> None:
    """The Panda's posture term moves no camera to first order (J q̇_n = 0, pose change O(ε²)) and pulls the
    joints toward the ready posture; the UR5 (six joints) has none."""
    robot = vr.load_robot(vr.ArmRig(model="panda"))
    q = robot.ready_q + np.array([0.3, -0.2, 0.4, 0.3, -0.5, 0.2, 0.1])
    xi = np.array([0.02, -0.01, 0.03, 0.05, -0.04, 0.02])
    with_posture = vr.screw_to_qdot(robot, q, xi)
    plain = vr.solve_screw(vr.camera_jacobian(robot, q), xi, q, robot.lower, robot.upper, robot.velocity_limit)
    q_null = with_posture.qdot - plain.qdot
    assert np.linalg.norm(q_null) > 0.1  # [rad/s] it does move the joints
    np.testing.assert_allclose(with_posture.realised, plain.realised, atol=1e-12)
    T0 = vr.camera_pose(robot, q)
    moved = [np.linalg.norm(vr.pose_log(T0, vr.camera_pose(robot, q + eps * q_null))) for eps in (1e-3, 1e-4)]
    assert moved[0] < 1e-5 and moved[1] < 0.02 * moved[0]  # quadratic in ε: the first order vanishes
    assert q_null @ (robot.ready_q - q) > 0
    ur5 = vr.load_robot()
    q6 = np.array([0.0, -1.9, 2.08, -2.54, -0.96, -0.52])
    J6 = vr.camera_jacobian(ur5, q6)
    plain6 = vr.solve_screw(J6, xi, q6, ur5.lower, ur5.upper, ur5.velocity_limit, names=ur5.joint_names)
    np.testing.assert_array_equal(vr.screw_to_qdot(ur5, q6, xi).qdot, plain6.qdot)


def test_a_short_arm_is_placed_within_reach() -> None:
    """The UR3, which cannot take the default view from the origin, stands closer to the part, its shoulder
    PLACEMENT_SHARE of its reach from the default view's camera; the UR5, UR10 and Panda stay at the origin."""
    T_world_part = vc.PartConfig().T_world_part
    for model in ("ur5", "ur10", "panda"):
        np.testing.assert_array_equal(placed_base(vr.ArmRig(model=model), T_world_part), np.eye(4))
    rig = vr.ArmRig(model="ur3")
    T = placed_base(rig, T_world_part)
    shoulder = T[:3, 3] + [0.0, 0.0, rig.shoulder_height_m]
    assert np.isclose(np.linalg.norm(default_view_eye(T_world_part) - shoulder), PLACEMENT_SHARE * rig.reach_m)
    assert T[2, 3] == 0.0 and np.linalg.norm(T[:2, 3]) > 0.1
    at_origin = vc.CellConfig(rig=rig)  # the UR3 cannot take the default view from the UR5's place
    with pytest.raises(vr.UnreachableError, match="from the UR3 shoulder"):
        vr.solve_ik(vr.load_robot(rig), vc.default_desired_pose(at_origin), rig.ready_q, vr.IkConfig(restarts=5))


def test_the_default_view_is_reachable_by_every_placed_arm() -> None:
    """IK reaches the default desired view for each arm, standing where the scenario places it."""
    scenario = load_scenario("translation")
    for model in ("ur3", "ur10", "panda"):
        config = cell_config(scenario.with_robot(model))
        robot = vr.load_robot(config.rig)
        target = vc.default_desired_pose(config)
        q = vr.solve_ik(robot, target, robot.ready_q)
        assert pose_error(vr.camera_pose(robot, q), target)[0] < 1e-9


def test_bad_robot_name_exits_2_naming_it(capsys: pytest.CaptureFixture[str]) -> None:
    """--robot ur7 exits 2 with a message naming it and the closest arm."""
    assert main(["run", "--robot", "ur7"]) == 2
    assert "model = 'ur7': not a known arm; did you mean 'ur5'?" in capsys.readouterr().err


def test_missing_flange_frame_exits_2_naming_it_and_the_arm(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    """A flange frame the URDF lacks exits 2 naming the frame, the arm used and the closest link."""
    path = tmp_path / "flange.toml"
    path.write_text(TRANSLATION.read_text() + '\n[robot]\nmodel = "panda"\nflange_frame = "panda_hand_tpc"\n')
    assert main(["run", "--scenario", str(path), "--summary", str(tmp_path / "s.json")]) == 2
    err = capsys.readouterr().err
    assert "[robot] flange_frame = 'panda_hand_tpc': the Panda model" in err and "did you mean 'panda_hand_tcp'" in err


def test_unknown_robot_key_and_missing_urdf_exit_2(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    """An unknown [robot] key gets a did-you-mean; a URDF path that does not exist is named."""
    text = TRANSLATION.read_text()
    (tmp_path / "key.toml").write_text(text + '\n[robot]\nmodle = "ur10"\n')
    assert main(["run", "--scenario", str(tmp_path / "key.toml")]) == 2
    assert "did you mean 'model'" in capsys.readouterr().err
    (tmp_path / "urdf.toml").write_text(text + f'\n[robot]\nmodel = "{tmp_path / "arm.urdf"}"\n')
    assert main(["run", "--scenario", str(tmp_path / "urdf.toml")]) == 2
    assert f"model = '{tmp_path / 'arm.urdf'}': no such URDF file" in capsys.readouterr().err


def test_translation_converges_with_the_redundant_panda() -> None:
    """`translation` with the 7-joint Panda (null-space posture term, locked fingers) reaches the taught pose
    within 0.5 mm and 0.05° from rendered images. (The UR10's runs and `complex` are measured in the README and
    kept out of the suite for its time: each costs 10–30 s.)"""
    from vs_lines.loop.run_cell import teach_and_servo

    scenario = load_scenario("translation").with_robot("panda")
    run = teach_and_servo(scenario, cell_loop(scenario))
    assert run.config.rig.name == "Panda" and len(run.config.rig.joints) == 7
    assert run.result.status == "converged", run.result.message
    assert run.result.translation_error_m < 0.5e-3 and np.degrees(run.result.rotation_error_rad) < 0.05


@pytest.mark.parametrize("model", ["ur10", "panda"])
def test_the_torch_camera_and_laser_ride_every_arms_flange(model: str) -> None:
    """In the shop scene, at the default view, the TCP site is T_world_camera · T_camera_tcp and its axis goes
    through the junction, the eye camera is Pinocchio's camera, and the laser lands on the plates."""
    from vs_lines.cell.torch import TCP_SITE, T_camera_tcp
    from vs_lines.model.scenery import scene_preset

    config = cell_config(load_scenario("translation").with_robot(model).with_scene("shop"))
    cell, robot = vc.make_cell(config), vr.load_robot(config.rig)
    target = vc.default_desired_pose(config)
    vc.set_joint_positions(cell, vr.solve_ik(robot, target, robot.ready_q))
    assert config.scene == scene_preset("shop")
    assert pose_error(vc.camera_pose(cell), target)[0] < 1e-9
    T_world_tcp = vc.camera_pose(cell) @ T_camera_tcp()
    site = cell.model.site(TCP_SITE).id
    np.testing.assert_allclose(cell.data.site_xpos[site], T_world_tcp[:3, 3], atol=1e-9)
    to_junction = vc.part_pose(cell)[:3, 3] - T_world_tcp[:3, 3]
    assert np.linalg.norm(np.cross(to_junction, T_world_tcp[:3, 2])) < 1e-6
    hit = vc.cast_laser(cell)
    assert hit is not None
    in_part = np.linalg.inv(vc.part_pose(cell)) @ np.r_[hit.point, 1.0]
    assert np.all(in_part[:3] > -0.02) and np.all(in_part[:3] < 0.4)  # on the plates, not the floor


def _own_urdf(tmp_path: Path, mesh_dir: Path | None) -> Path:
    """The UR10's URDF as a user's file: wrist 3 continuous, meshes by absolute path (or a missing folder)."""
    text = vr.ArmRig(model="ur10").urdf_path().read_text()
    root = ET.fromstring(text)
    for joint in root.findall("joint"):
        if joint.get("name") == "wrist_3_joint":
            joint.set("type", "continuous")
            joint.remove(joint.find("limit"))
            ET.SubElement(joint, "limit", effort="54.0", velocity="3.2")
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "").split("/meshes/")[-1]
        mesh.set("filename", str((mesh_dir or tmp_path / "nowhere") / name))
    path = tmp_path / "my_arm.urdf"
    path.write_text(ET.tostring(root, encoding="unicode"))
    return path


def test_a_urdf_path_with_a_continuous_joint_builds_both_models(tmp_path) -> None:
    """A URDF given by path (named by its stem) builds the cell and the Pinocchio model, one coordinate per joint
    (its continuous joint within [−2π, 2π]), with the same camera pose."""
    erd_meshes = vr.ArmRig(model="ur10").urdf_path().parents[1] / "meshes"
    rig = vr.ArmRig(model=str(_own_urdf(tmp_path, erd_meshes)))
    robot, cell = vr.load_robot(rig), vc.make_cell(vc.CellConfig(rig=rig))
    assert rig.name == "my_arm" and robot.nq == robot.model.nv == 6 and cell.model.nq == 6
    assert robot.upper[5] == pytest.approx(2 * np.pi) and robot.velocity_limit[5] == 3.2
    q = random_q(robot, np.random.default_rng(4), 1)[0]
    vc.set_joint_positions(cell, q)
    assert pose_error(vc.camera_pose(cell), vr.camera_pose(robot, q))[0] < 1e-9


def test_a_urdf_with_missing_meshes_exits_2_naming_the_mesh(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    """A mesh the URDF names but that does not exist is bad input: exit 2 naming the file and the mesh."""
    path = _own_urdf(tmp_path, None)
    assert main(["run", "--robot", str(path), "--summary", str(tmp_path / "s.json")]) == 2
    err = capsys.readouterr().err
    assert "my_arm model" in err and "nowhere" in err and "is not found" in err
