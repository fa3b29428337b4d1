"""[camera] calibration: OpenCV FileStorage and ROS CameraInfo YAML files, read into what the vision and the
robot are told; the simulated camera stays the [camera] keys' (or the file's, when they are absent)."""

from pathlib import Path

import numpy as np
import pytest

from vs_lines.cli import main
from vs_lines.config.scenario import load_scenario
from vs_lines.errors import CalibrationError, ScenarioError
from vs_lines.geometry.calibration import CameraCalibration
from vs_lines.geometry.se3 import make_pose, so3_exp
from vs_lines.loop.setups import cell_config, cell_loop, kinematic_setup
from vs_lines.vision.calibration_file import read_calibration, write_calibration

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "calibrated_camera"
ROS = """image_width: 640
image_height: 480
camera_name: eye
camera_matrix:
  rows: 3
  cols: 3
  data: [530.0, 0.0, 304.5, 0.0, 500.0, 254.5, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.2, 0.01, 0.001, -0.002, 0.0]
"""


def _scenario(tmp_path: Path, camera: str, imaging: str = "") -> Path:
    path = tmp_path / "scenario.toml"
    path.write_text('[desired]\ndistance = 0.5\nview_direction = [-1, -1, -1]\nup = [0, 0, 1]\n'
                    '[initial]\ntranslation = [0.02, 0, 0]\nrotation_vector = [0, 0, 0]\n'
                    f'[camera]\n{camera}\n' + (f"[imaging]\n{imaging}\n" if imaging else ""))
    return path


def test_a_ros_camera_info_is_read(tmp_path):
    (tmp_path / "ros.yaml").write_text(ROS)
    calibration = read_calibration(tmp_path / "ros.yaml")
    assert calibration.pinhole == (530.0, 500.0, 304.5, 254.5)
    assert calibration.distortion == (-0.2, 0.01, 0.001, -0.002, 0.0)
    assert (calibration.width, calibration.height, calibration.T_flange_camera) == (640, 480, None)


def test_an_opencv_file_round_trips_with_its_mount(tmp_path):
    mount = make_pose(so3_exp(np.array([0.1, -0.2, 0.3])), [0.01, -0.02, 0.05])
    written = CameraCalibration(np.array([[531.25, 0, 300.125], [0, 499.5, 250.75], [0, 0, 1]]),
                                (-0.21, 0.05, 0.0, 0.001, -0.01), 640, 480, mount)
    write_calibration(tmp_path / "cv.yaml", written)
    assert (tmp_path / "cv.yaml").read_text().count("!!opencv-matrix") == 3
    read = read_calibration(tmp_path / "cv.yaml")
    np.testing.assert_allclose(read.K, written.K, rtol=1e-15)
    np.testing.assert_allclose(read.distortion, written.distortion, rtol=1e-15)
    assert read.T_flange_camera is not None
    np.testing.assert_allclose(read.T_flange_camera, mount, atol=1e-15)


@pytest.mark.parametrize(("text", "message"), [
    (ROS.replace("image_height: 480\n", ""), "no node image_height"),
    (ROS.replace("camera_matrix:", "camera_mtx:"), "no node camera_matrix"),
    (ROS.replace("rows: 3\n  cols: 3", "rows: 2\n  cols: 3"), "camera_matrix: data must be a list of rows × cols"),
    (ROS.replace("530.0, 0.0, 304.5", "530.0, 3.0, 304.5"), "camera_matrix must be"),
    (ROS.replace("plumb_bob", "equidistant"), "distortion_model = 'equidistant'"),
    (ROS.replace("image_width: 640", "image_width: -640"), "image_width must be an integer in \\[1, 65536\\]"),
    ("camera_matrix: [1, 2\n  : :", "not a readable YAML file"),
    ("", "not a readable YAML file"),
])
def test_a_malformed_file_names_itself_and_its_node(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(CalibrationError, match=message) as caught:
        read_calibration(path)
    assert str(path) in str(caught.value)


def test_the_scenario_reads_its_calibration_beside_it(tmp_path):
    (tmp_path / "ros.yaml").write_text(ROS)
    scenario = load_scenario(_scenario(tmp_path, 'calibration = "ros.yaml"'))
    assert kinematic_setup(scenario).camera.pinhole == (530.0, 500.0, 304.5, 254.5)  # the camera is the file's
    assert scenario.imaging().distortion == (-0.2, 0.01, 0.001, -0.002, 0.0)
    told = cell_loop(scenario).calibration
    assert told is not None and told.pinhole == (530.0, 500.0, 304.5, 254.5) and told.distortion[0] == -0.2
    told = load_scenario(_scenario(tmp_path, 'calibration = "ros.yaml"\nfx = 520.0\nfy = 520.0\ncx = 319.5\n'
                                   'cy = 239.5\ndistortion = [-0.1, 0, 0, 0, 0]\nmount_translation = [0, 0.01, 0.05]'))
    assert kinematic_setup(told).camera.pinhole == (520.0, 520.0, 319.5, 239.5)  # the camera is the keys'
    assert told.imaging().distortion == (-0.1, 0.0, 0.0, 0.0, 0.0)
    loop = cell_loop(told)
    assert loop.calibration is not None and loop.calibration.pinhole == (530.0, 500.0, 304.5, 254.5)  # told
    np.testing.assert_allclose(cell_config(told).rig.T_flange_camera[:3, 3], [0, 0.01, 0.05])


def test_bad_calibration_settings_are_refused_by_name(tmp_path):
    with pytest.raises(ScenarioError, match=r"\[camera\] calibration = 'nowhere.yaml'.*no such calibration file"):
        cell_loop(load_scenario(_scenario(tmp_path, 'calibration = "nowhere.yaml"')))
    (tmp_path / "big.yaml").write_text(ROS.replace("image_width: 640", "image_width: 800"))
    with pytest.raises(ScenarioError, match="800×480 image, the .camera. is 640×480: set .camera. width = 800"):
        kinematic_setup(load_scenario(_scenario(tmp_path, 'calibration = "big.yaml"')))
    with pytest.raises(ScenarioError, match="set only one of them"):
        load_scenario(_scenario(tmp_path, "distortion = [-0.1, 0, 0, 0, 0]",
                                "distortion = [-0.1, 0, 0, 0, 0]")).imaging()
    with pytest.raises(ScenarioError, match="did you mean 'calibration'"):
        load_scenario(_scenario(tmp_path, 'calibraton = "x.yaml"'))


def test_the_cli_exits_2_naming_the_file_and_the_node(tmp_path, capsys):
    (tmp_path / "cut.yaml").write_text(ROS.replace("distortion_coefficients:", "distortion:"))
    assert main(["run", "--sim", "kinematic", "--scenario", str(_scenario(tmp_path, 'calibration = "cut.yaml"'))]) == 2
    error = capsys.readouterr().err
    assert "cut.yaml" in error and "no node distortion_coefficients" in error and "Traceback" not in error


def test_the_example_files_are_the_cameras_they_say():
    right, nominal = read_calibration(EXAMPLE / "camera.yaml"), read_calibration(EXAMPLE / "nominal.yaml")
    scenario = load_scenario(EXAMPLE / "camera.toml")
    assert kinematic_setup(scenario).camera.pinhole == right.pinhole
    assert scenario.imaging().distortion == right.distortion == (-0.2, 0.0, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(nominal.K, kinematic_setup(scenario).camera.__class__().K, atol=1e-5)


def test_a_distorting_calibrated_camera_told_its_calibration_converges_in_the_cell(tmp_path):
    """fx ≠ fy, the principal point 15 px off centre, k1 = −0.2: rendered wide and distorted, undistorted by
    the vision with the calibration it is told, servoed back to the taught pose."""
    from vs_lines.loop.run_cell import teach_and_servo

    keys = ("fx = 530.0\nfy = 500.0\ncx = 304.5\ncy = 254.5\ndistortion = [-0.2, 0, 0, 0, 0]\n"
            f"calibration = {str(EXAMPLE / 'camera.yaml')!r}")
    scenario = load_scenario(_scenario(tmp_path, keys))
    result = teach_and_servo(scenario, cell_loop(scenario)).result
    assert result.status == "converged", result.message
    assert result.translation_error_m < 5e-4 and np.degrees(result.rotation_error_rad) < 0.05
