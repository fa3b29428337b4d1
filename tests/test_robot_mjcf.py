"""Tests of an arm given as an MJCF file (``[robot] model = "arm.xml"``). The fixture is made at test time: the
UR5 URDF of example-robot-data loaded into MuJoCo and saved as MJCF, with what a user's file carries that the
cell adds itself (a floor, a shadow-casting light, a camera, velocity actuators, a keyframe) and a gripper finger
off the chain. Checked: the same MJCF text in MuJoCo and Pinocchio (camera poses to 1e-9 over random q, with the
flange a body or a site), Jacobians against finite differences, IK round trips, the MJCF UR5 is the URDF UR5,
limits read from the file, orientations and degrees as MuJoCo reads them, and clear errors (exit 2)."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest
from arm_checks import check_ik_round_trip, check_jacobian_by_finite_differences, random_q

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.assets import urdf_for_mujoco
from vs_lines.cli import main
from vs_lines.config.scenario import load_scenario
from vs_lines.geometry import pose_error
from vs_lines.geometry.se3 import so3_exp
from vs_lines.loop.setups import cell_config

TRANSLATION = Path(load_scenario("translation").source)
#: The site the fixture adds on ``tool0``: 10 cm out, 1 cm aside, pitched by 0.4 rad.
SITE_POS, SITE_QUAT = [0.0, 0.01, 0.1], [np.cos(0.2), 0.0, np.sin(0.2), 0.0]


def write_mjcf(path: Path, velocity_actuators: bool = True) -> Path:
    """The URDF UR5 saved by MuJoCo as MJCF at ``path``, with a floor, a light, a camera, a keyframe, a finger
    on a slide joint off the chain, a site ``tcp`` on ``tool0`` and (optionally) velocity actuators whose
    ``ctrlrange`` is twice the URDF's velocity limit on a gear of 2. MuJoCo writes 6 significant digits: the body
    and site poses and joint ranges are written back from the compiled model at full precision."""
    ur5 = vr.ArmRig()
    spec = mujoco.MjSpec.from_string(urdf_for_mujoco(ur5))
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 0.1])
    spec.worldbody.add_light(name="sun", pos=[0, 0, 3], castshadow=True)
    spec.body("tool0").add_site(name="tcp", pos=SITE_POS, quat=SITE_QUAT)
    finger = spec.body("wrist_3_link").add_body(name="finger", pos=[0, 0.05, 0])
    finger.add_joint(name="finger_joint", type=mujoco.mjtJoint.mjJNT_SLIDE, range=[0, 0.04])
    finger.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.01, 0.01, 0.01])
    spec.body("wrist_1_link").add_camera(name="wristcam")
    if velocity_actuators:
        for joint, speed in zip(ur5.joints, ur5.velocity_limit, strict=True):
            actuator = spec.add_actuator(name=f"v_{joint}", target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
            actuator.set_to_velocity(kv=10.0)
            actuator.ctrlrange, actuator.gear[0] = [-2 * speed, 2 * speed], 2.0
    spec.add_key(name="home", qpos=np.zeros(7))
    model = spec.compile()
    root = ET.fromstring(spec.to_xml())
    for tag, find in (("body", model.body), ("site", model.site)):
        for element in root.iter(tag):
            compiled = find(element.get("name"))
            element.set("pos", " ".join(map(repr, compiled.pos.tolist())))
            element.set("quat", " ".join(map(repr, compiled.quat.tolist())))
    for joint in root.iter("joint"):
        joint.set("range", " ".join(map(repr, model.joint(joint.get("name")).range.tolist())))
    path.write_text(ET.tostring(root, encoding="unicode"))
    return path


@pytest.fixture(scope="module")
def mjcf(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_mjcf(tmp_path_factory.mktemp("mjcf") / "ur5_mjcf.xml")


@pytest.fixture(scope="module", params=["tool0", "tcp"])
def arm(request: pytest.FixtureRequest, mjcf: Path) -> vr.RobotModel:
    """The MJCF UR5, its flange the body ``tool0`` or the site ``tcp``."""
    return vr.load_robot(vr.ArmRig(model=str(mjcf), flange_frame=request.param))


def max_camera_disagreement(cell: vc.Cell, robot: vr.RobotModel, configurations: np.ndarray) -> float:
    """The largest translation [m] or rotation [rad] between MuJoCo's and Pinocchio's camera over q's."""
    errors = []
    for q in configurations:
        vc.set_joint_positions(cell, q)
        errors.append(max(pose_error(vc.camera_pose(cell), vr.camera_pose(robot, q))))
    return float(max(errors))


def test_the_chain_limits_and_what_the_cell_strips(mjcf: Path) -> None:
    """The arm's six joints (the finger locked), velocity limits from the actuators' ctrlrange / gear and torque
    limits equal the URDF's; Pinocchio's and MuJoCo's position limits are the file's; in the cell the file's
    actuators, light, floor and keyframe are gone (the cell's six servos and two lights remain), its camera kept."""
    rig, ur5 = vr.ArmRig(model=str(mjcf)), vr.ArmRig()
    assert rig.name == "ur5_mjcf" and rig.chain.format == "mjcf"
    assert rig.joints == ur5.joints and rig.chain.locked == ("finger_joint",)
    np.testing.assert_array_equal(rig.velocity_limit, ur5.velocity_limit)
    np.testing.assert_array_equal(rig.chain.effort, ur5.chain.effort)
    robot, cell = vr.load_robot(rig), vc.make_cell(vc.CellConfig(rig=rig))
    ranges = {j.get("name"): np.array(j.get("range", "").split(), dtype=float) for j in ET.parse(mjcf).iter("joint")}
    for i, name in enumerate(rig.joints):
        np.testing.assert_array_equal([robot.lower[i], robot.upper[i]], ranges[name])
        np.testing.assert_array_equal(cell.model.joint(f"ur5_mjcf/{name}").range, ranges[name])
    np.testing.assert_array_equal(robot.velocity_limit, rig.velocity_limit)
    model = cell.model
    assert model.nq == 6 and model.nu == 6 and model.nkey == 0
    assert [model.light(i).name for i in range(model.nlight)] == ["key", "fill"]
    assert sum(model.geom_type == mujoco.mjtGeom.mjGEOM_PLANE) == 1  # the cell's floor only
    assert model.camera("ur5_mjcf/wristcam").id >= 0


def test_mujoco_and_pinocchio_agree_on_the_camera(mjcf: Path) -> None:
    """Over 200 seeded configurations the cell's and Pinocchio's camera poses agree to 1e-9 m and rad, the
    flange a body or a site, the base moved and turned."""
    base = vr.pose([0.05, -0.1, 0.0], so3_exp(np.array([0.0, 0.0, 0.3])))
    for flange in ("tool0", "tcp"):
        rig = vr.ArmRig(model=str(mjcf), flange_frame=flange, T_world_base=base)
        robot = vr.load_robot(rig)
        cell = vc.make_cell(vc.CellConfig(rig=rig))
        assert max_camera_disagreement(cell, robot, random_q(robot, np.random.default_rng(5), 200)) < 1e-9


def test_the_mjcf_ur5_is_the_urdf_ur5(mjcf: Path) -> None:
    """Same forward kinematics as the URDF UR5 to 1e-9 (on tool0; on the site, the URDF's camera moved by the
    site's pose), same shoulder height and reach."""
    urdf = vr.load_robot()
    on_body = vr.load_robot(vr.ArmRig(model=str(mjcf)))
    T_tool0_site = vr.pose(SITE_POS, so3_exp(np.array([0.0, 0.4, 0.0])))
    urdf_site = vr.load_robot(vr.ArmRig(T_flange_camera=T_tool0_site @ urdf.rig.T_flange_camera))
    on_site = vr.load_robot(vr.ArmRig(model=str(mjcf), flange_frame="tcp"))
    for q in random_q(urdf, np.random.default_rng(3), 100):
        assert max(pose_error(vr.camera_pose(on_body, q), vr.camera_pose(urdf, q))) < 1e-9
        assert max(pose_error(vr.camera_pose(on_site, q), vr.camera_pose(urdf_site, q))) < 1e-9
    assert on_body.rig.shoulder_height_m == pytest.approx(urdf.rig.shoulder_height_m, abs=1e-12)
    assert on_body.rig.reach_m == pytest.approx(urdf.rig.reach_m, abs=1e-12)


def test_camera_jacobian_matches_finite_differences(arm: vr.RobotModel) -> None:
    """J q̇ equals the camera's body twist log(T(q)⁻¹ T(q + ε q̇))/ε, flange a body or a site."""
    check_jacobian_by_finite_differences(arm)


def test_ik_round_trip(arm: vr.RobotModel) -> None:
    """IK from q = 0 (a path's ready posture) reaches poses made by forward kinematics to 1e-9, within limits."""
    check_ik_round_trip(arm)


@pytest.mark.parametrize("orientation", ['euler="30 -40 50"', 'axisangle="1 2 3 70"', 'xyaxes="1 1 0 -1 1 1"',
                                         'zaxis="0.3 -0.2 1"', 'quat="0.9 0.1 -0.3 0.2"'])
def test_degrees_orientations_and_an_unlimited_hinge_as_mujoco_reads_them(tmp_path: Path, mjcf: Path,
                                                                          orientation: str) -> None:
    """With ``angle="degree"``, the shoulder body turned in each MJCF form and wrist 3 without a range: the
    shoulder height is MuJoCo's joint anchor above the base, wrist 3 gets [−360°, 360°] (one coordinate in
    Pinocchio), and both models agree on the camera; the top body's own pose in the file is dropped (it is the
    base, placed by the rig)."""
    root = ET.parse(mjcf).getroot()
    root.find("compiler").set("angle", "degree")  # type: ignore[union-attr]
    for joint in root.iter("joint"):
        joint.set("range", " ".join(str(np.degrees(float(v))) for v in joint.get("range", "").split()))
        if joint.get("name") == "wrist_3_joint":
            del joint.attrib["range"]
    top = next(root.iter("body"))
    top.set("pos", "0.1 -0.2 0.3")
    shoulder = top.find("body")
    del shoulder.attrib["quat"]  # type: ignore[union-attr]
    key, value = orientation.split("=")
    shoulder.set(key, value.strip('"'))  # type: ignore[union-attr]
    path = tmp_path / "turned.xml"
    path.write_text(ET.tostring(root, encoding="unicode"))
    rig = vr.ArmRig(model=str(path))
    robot, cell = vr.load_robot(rig), vc.make_cell(vc.CellConfig(rig=rig))
    mujoco.mj_forward(cell.model, cell.data)
    vc.set_joint_positions(cell, np.zeros(6))
    anchor = cell.data.xanchor[cell.model.joint("turned/shoulder_lift_joint").id]
    assert rig.shoulder_height_m == pytest.approx(anchor[2], abs=1e-12)  # the base at the world's origin
    assert abs(rig.shoulder_height_m - 0.089159) > 1e-3  # the turn moved the shoulder
    assert robot.nq == 6 and robot.upper[5] == pytest.approx(2 * np.pi)
    assert max_camera_disagreement(cell, robot, random_q(robot, np.random.default_rng(1), 20)) < 1e-9


def test_without_velocity_actuators_the_limit_must_be_given(tmp_path: Path, capsys) -> None:
    """An MJCF with no velocity actuators exits 2 saying which key to add; [robot] velocity_limit = one number
    applies to every joint, a list to each; a bad one is named."""
    path = write_mjcf(tmp_path / "bare.xml", velocity_actuators=False)
    scenario = tmp_path / "bare.toml"
    robot = f'\n[robot]\nmodel = "{path}"\n'
    scenario.write_text(TRANSLATION.read_text() + robot)
    assert main(["run", "--scenario", str(scenario), "--summary", str(tmp_path / "s.json")]) == 2
    err = capsys.readouterr().err
    assert "[robot] velocity_limit is needed: the bare model" in err and "add [robot] velocity_limit = " in err
    scenario.write_text(TRANSLATION.read_text() + robot + "velocity_limit = 2.5\n")
    np.testing.assert_array_equal(cell_config(load_scenario(scenario)).rig.velocity_limit, np.full(6, 2.5))
    scenario.write_text(TRANSLATION.read_text() + robot + "velocity_limit = [1, 2, 3, 4, 5, 6]\n")
    assert vr.load_robot(cell_config(load_scenario(scenario)).rig).velocity_limit.tolist() == [1, 2, 3, 4, 5, 6]
    for bad, message in (("[1, 2]", "must be one number > 0 or 6 numbers > 0 [rad/s]"),
                         ("-1", "velocity_limit = -1: must be a finite number, or a list of them, each > 0")):
        scenario.write_text(TRANSLATION.read_text() + robot + f"velocity_limit = {bad}\n")
        assert main(["run", "--scenario", str(scenario), "--summary", str(tmp_path / "s.json")]) == 2
        assert message in capsys.readouterr().err


def test_bad_paths_and_frames_exit_2_naming_them(tmp_path: Path, mjcf: Path, capsys) -> None:
    """A missing MJCF, a flange neither body nor site (closest name offered), an MJCF that is not one, and a
    mesh that is not found each exit 2 with a message naming the file and what is missing."""
    summary = ["--summary", str(tmp_path / "s.json")]
    assert main(["run", "--robot", str(tmp_path / "arm.xml"), *summary]) == 2
    assert f"model = '{tmp_path / 'arm.xml'}': no such MJCF file" in capsys.readouterr().err
    scenario = tmp_path / "flange.toml"
    scenario.write_text(TRANSLATION.read_text() + f'\n[robot]\nmodel = "{mjcf}"\nflange_frame = "tpc"\n')
    assert main(["run", "--scenario", str(scenario), *summary]) == 2
    err = capsys.readouterr().err
    assert f"[robot] flange_frame = 'tpc': the ur5_mjcf model {mjcf} has no such frame" in err
    assert "did you mean 'tcp'?" in err
    (tmp_path / "odd.xml").write_text("<scene/>")
    assert main(["run", "--robot", str(tmp_path / "odd.xml"), *summary]) == 2
    assert "the odd model" in (err := capsys.readouterr().err) and "is neither a URDF nor an MJCF" in err
    moved = tmp_path / "moved.xml"
    moved.write_text(mjcf.read_text().replace("collision/base.stl", "collision/nowhere.stl"))
    assert main(["run", "--robot", str(moved), *summary]) == 2
    assert "the moved model" in (err := capsys.readouterr().err) and "nowhere.stl' is not found" in err


def test_default_classes_velocity_shortcuts_and_asset_folders(tmp_path: Path, mjcf: Path) -> None:
    """Joint ranges from nested ``<default>`` classes (``childclass`` on the top body, ``class`` on the elbow),
    ``<velocity>`` actuators whose ctrlrange and gear come from their class, and meshes relative to
    ``<compiler meshdir>``: the limits are the classes' in the chain, in Pinocchio and in MuJoCo, and the cell
    builds with the meshes found."""
    root = ET.parse(mjcf).getroot()
    defaults = ET.Element("default")
    wide = ET.SubElement(defaults, "default", {"class": "wide"})
    ET.SubElement(wide, "joint", range="-4 4")
    ET.SubElement(ET.SubElement(wide, "default", {"class": "elbow"}), "joint", range="-2.5 2.5")
    ET.SubElement(ET.SubElement(defaults, "default", {"class": "servo"}), "velocity", ctrlrange="-3 3", gear="1.5")
    for joint in root.iter("joint"):
        del joint.attrib["range"]
        if joint.get("name") == "elbow_joint":
            joint.set("class", "elbow")
    root.insert(1, defaults)
    next(root.iter("body")).set("childclass", "wide")
    actuators = root.find("actuator")
    for actuator in list(actuators):  # type: ignore[arg-type]
        actuators.remove(actuator)  # type: ignore[union-attr]
        ET.SubElement(actuators, "velocity", {"joint": actuator.get("joint", ""), "class": "servo", "kv": "10"})
    meshes = [mesh for mesh in root.iter("mesh") if "file" in mesh.attrib]
    folder = Path(meshes[0].get("file", "")).parent
    root.find("compiler").set("meshdir", os.path.relpath(folder, tmp_path))  # type: ignore[union-attr]
    for mesh in meshes:
        mesh.set("file", Path(mesh.get("file", "")).name)
    path = tmp_path / "classes.xml"
    path.write_text(ET.tostring(root, encoding="unicode"))
    rig = vr.ArmRig(model=str(path))
    expected = np.array([4.0, 4.0, 2.5, 4.0, 4.0, 4.0])
    np.testing.assert_allclose(rig.velocity_limit, np.full(6, 2.0))
    robot, cell = vr.load_robot(rig), vc.make_cell(vc.CellConfig(rig=rig))
    np.testing.assert_array_equal(robot.upper, expected)
    np.testing.assert_array_equal(cell.model.jnt_range[:, 1], expected)
    assert f'file="{folder / "base.stl"}"' in rig.chain.text and "meshdir" not in rig.chain.text


@pytest.mark.parametrize("offsets", [False, True])
def test_reach_bounds_the_flange_and_is_not_vacuous(tmp_path: Path, mjcf: Path, offsets: bool) -> None:
    """Over 3000 configurations (MuJoCo's kinematics of the chain's text) the flange, the body ``tool0`` or the
    site ``tcp``, never lies farther from the shoulder joint's anchor than reach_m, and comes within 25 % of it;
    also with hinges placed off their bodies' origins (``pos`` on the shoulder lift and wrist 1)."""
    path = mjcf
    if offsets:
        root = ET.parse(mjcf).getroot()
        for joint in root.iter("joint"):
            if joint.get("name") in ("shoulder_lift_joint", "wrist_1_joint"):
                joint.set("pos", "0.02 -0.03 0.05")
        path = tmp_path / "offsets.xml"
        path.write_text(ET.tostring(root, encoding="unicode"))
    for flange in ("tool0", "tcp"):
        rig = vr.ArmRig(model=str(path), flange_frame=flange)
        model = mujoco.MjModel.from_xml_string(rig.chain.text)
        data = mujoco.MjData(model)
        shoulder = model.joint("shoulder_lift_joint").id
        distances = []
        for q in np.random.default_rng(2).uniform(-np.pi, np.pi, size=(3000, 6)):
            data.qpos[:] = q
            mujoco.mj_kinematics(model, data)
            point = data.site_xpos[model.site(flange).id] if flange == "tcp" else data.xpos[model.body(flange).id]
            distances.append(np.linalg.norm(point - data.xanchor[shoulder]))
        assert max(distances) <= rig.reach_m
        assert max(distances) > 0.75 * rig.reach_m


def _edit_joint(joint_name: str, /, **attributes: str):
    """An edit of the MJCF: the joint ``joint_name`` given ``attributes`` ("" removes one)."""
    def edit(root: ET.Element) -> None:
        joint = next(j for j in root.iter("joint") if j.get("name") == joint_name)
        for key, value in attributes.items():
            joint.attrib.pop(key, None) if value == "" else joint.set(key, value)
    return edit


def _add_freejoint(root: ET.Element) -> None:
    ET.SubElement(next(root.iter("body")), "freejoint", name="float")


def _add_include(root: ET.Element) -> None:
    ET.SubElement(root, "include", file="other.xml")


def _wrap_in_frame(root: ET.Element) -> None:
    parent = next(b for b in root.iter("body") if b.find("body[@name='wrist_3_link']") is not None)
    wrist = parent.find("body[@name='wrist_3_link']")
    parent.remove(wrist)  # type: ignore[arg-type]
    ET.SubElement(parent, "frame").append(wrist)  # type: ignore[arg-type]


@pytest.mark.parametrize(("edit", "message"), [
    (_add_freejoint, "body 'base_link' has a free joint; the arm must be fixed to the world"),
    (_edit_joint("wrist_1_joint", type="ball"), "joint 'wrist_1_joint' is a ball joint; the arm's joints must be"),
    (_edit_joint("elbow_joint", name=""), "body 'forearm_link' has a joint with no name; name it"),
    (_edit_joint("wrist_3_joint", type="slide", range=""), "slide joint 'wrist_3_joint' has no range; add range="),
    (_add_include, "<include> is not read; flatten the file first"),
    (_wrap_in_frame, "<frame> on the path to 'tool0' is not read; fold its pose into the bodies"),
])
def test_chains_it_cannot_read_are_refused_naming_the_file_and_the_body(tmp_path: Path, mjcf: Path, edit,
                                                                         message: str) -> None:
    """A free or ball joint, an unnamed joint, a slide with no range, an ``<include>`` or a ``<frame>`` on the
    chain is a clear error that names the file (and the body or joint)."""
    root = ET.parse(mjcf).getroot()
    edit(root)
    path = tmp_path / "bad_arm.xml"
    path.write_text(ET.tostring(root, encoding="unicode"))
    with pytest.raises(vr.RobotError, match=f"the bad_arm model {path}") as info:
        vr.ArmRig(model=str(path))
    assert message in str(info.value)
