"""A calibrated camera: fx ≠ fy and an off-centre principal point, rendered exactly and servoed with."""

from pathlib import Path

import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.config.scenario import load_scenario
from vs_lines.errors import ScenarioError
from vs_lines.geometry.camera import project
from vs_lines.loop.run_cell import teach_and_servo
from vs_lines.loop.setups import cell_loop, kinematic_setup
from vs_lines.model.arm import READY_Q
from vs_lines.plants.kinematic_run import simulate
from vs_lines.vision import Tracker

PINHOLE = (530.0, 500.0, 304.5, 254.5)  #: fx ≠ fy, principal point 15 px left of and 15 px below the centre


def _with_camera(tmp_path: Path, name: str, extra: str) -> Path:
    path = tmp_path / f"{name}.toml"
    source = Path(load_scenario(name).source).read_text()
    path.write_text(source.replace("[camera]", "[camera]\n" + extra, 1) if "[camera]" in source
                    else source + "\n[camera]\n" + extra)
    return path


def test_the_render_reproduces_the_configured_intrinsics():
    """The vision, given K, finds the junction where K projects its true position (to a twentieth of a pixel)."""
    config = vc.CellConfig(camera=vc.CameraConfig(pinhole=PINHOLE))
    cell = vc.make_cell(config)
    q = vr.solve_ik(vr.load_robot(config.rig), vc.default_desired_pose(config), READY_Q)
    vc.set_joint_positions(cell, q)
    renderer = vc.make_renderer(cell, profile="quality")  # multisampled in one render(): the bound is quality's
    try:
        K = vc.camera_intrinsics(cell)
        result = Tracker(K).track(renderer.render())
    finally:
        renderer.close()
    np.testing.assert_allclose(K[[0, 1, 0, 1], [0, 1, 2, 2]], PINHOLE)
    assert result.ok
    assert np.linalg.norm(result.junction_px - project(K, vc.ground_truth(cell).junction)) < 0.05


def test_a_calibrated_camera_servoes_in_both_simulators(tmp_path):
    keys = "fx = 530.0\nfy = 500.0\ncx = 304.5\ncy = 254.5\n"
    scenario = load_scenario(_with_camera(tmp_path, "translation", keys))
    kinematic = simulate(kinematic_setup(scenario), scenario.desired_pose(), scenario.initial_pose(),
                         keep_history=False)
    assert kinematic.status[0] == "converged" and kinematic.translation_error_m[0] < 1e-6
    result = teach_and_servo(scenario, cell_loop(scenario)).result
    assert result.status == "converged", result.message
    assert result.translation_error_m < 5e-4 and np.degrees(result.rotation_error_rad) < 0.05


def test_intrinsics_come_together_and_inside_the_image(tmp_path):
    with pytest.raises(ScenarioError, match="add cx, cy"):
        kinematic_setup(load_scenario(_with_camera(tmp_path, "translation", "fx = 530.0\nfy = 500.0\n")))
    with pytest.raises(ScenarioError, match="outside the 640×480 image"):
        kinematic_setup(load_scenario(_with_camera(tmp_path, "complex", "fx = 5.0\nfy = 5.0\ncx = 900.0\ncy = 10.0\n")
                      ))


@pytest.mark.parametrize("fovy", [5e-324, 1e-320])
def test_a_field_of_view_so_small_its_focal_length_overflows_is_refused(fovy):
    """Found by the property test of scenario files: a fovy whose tangent rounds to zero gave a
    ZeroDivisionError (a traceback) instead of the named error."""
    from vs_lines.errors import GeometryError
    from vs_lines.geometry.camera import intrinsics

    with pytest.raises(GeometryError, match="finite focal length"):
        intrinsics(fovy, 640, 480)
