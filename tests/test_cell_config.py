"""Tests of the cell configuration: bad values get clear errors naming the value and the valid range."""

import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines.model.arm import ArmRig


def test_negative_fovy_names_the_field_value_and_range() -> None:
    """fovy_deg = -10 is rejected with its valid range (0, 179] [deg], the one the scenario files use."""
    with pytest.raises(vc.CellError, match=r"^fovy_deg = -10: must be a finite number > 0 and ≤ 179 \[deg\]$"):
        vc.CameraConfig(fovy_deg=-10)


def test_the_cell_and_the_ideal_camera_share_defaults_and_ranges() -> None:
    """The cell's camera and laser and the kinematic simulator's take their defaults from vs_lines.settings, and
    refuse the same values."""
    from vs_lines.errors import GeometryError
    from vs_lines.kinematic import IdealCamera, LaserPointer

    ideal, camera = IdealCamera(), vc.CameraConfig()
    assert (ideal.fovy_deg, ideal.width, ideal.height) == (camera.fovy_deg, camera.width, camera.height)
    laser = vc.LaserConfig()
    mounted = LaserPointer.mounted(laser.baseline_m, laser.tilt_deg)
    np.testing.assert_array_equal(LaserPointer().origin, mounted.origin)
    for kwargs in ({"fovy_deg": 179.5}, {"width": 8}, {"height": 9000}):
        with pytest.raises(vc.CellError):
            vc.CameraConfig(**kwargs)
        with pytest.raises(GeometryError):
            IdealCamera(**kwargs)
    with pytest.raises(GeometryError, match=r"^tilt_deg = 61: must be a finite number ≥ -60 and ≤ 60 \[deg\]$"):
        LaserPointer.mounted(tilt_deg=61)


def test_resolution_above_the_offscreen_buffer_is_rejected_unless_enlarged() -> None:
    """1280×960 exceeds the default 640×480 buffer (error says how to fix); enlarging the buffer builds."""
    camera = vc.CameraConfig(width=1280, height=960)
    message = r"1280×960 exceeds the offscreen buffer 640×480.*offscreen to at least"
    with pytest.raises(vc.CellError, match=message):
        vc.CellConfig(camera=camera)
    cell = vc.make_cell(vc.CellConfig(camera=camera, offscreen=(1280, 960)))
    assert (cell.model.vis.global_.offwidth, cell.model.vis.global_.offheight) == (1280, 960)
    assert tuple(cell.model.cam_resolution[cell.eye_camera]) == (1280, 960)


def test_part_out_of_reach_is_rejected() -> None:
    """A part 2 m away raises CellError with its default view's distance from the shoulder and the reach."""
    reach = ArmRig().reach_m  # the chain's length beyond the shoulder, read from the URDF
    message = rf"part\.position \[2\.0, 0\.5, 0\.1\] m puts the camera .* 1\.7\d\d m from the UR5 .* {reach:.3f} m"
    with pytest.raises(vc.CellError, match=message):
        vc.CellConfig(part=vc.PartConfig(position=np.array([2.0, 0.5, 0.1])))


def test_unknown_keys_list_the_valid_ones() -> None:
    """An unknown key, in a section or at the top, raises CellError listing the valid keys."""
    with pytest.raises(vc.CellError, match=r"unknown key 'fovy' in \[camera\]; valid keys: fovy_deg, width"):
        vc.cell_config_from_mapping({"camera": {"fovy": 60}})
    with pytest.raises(vc.CellError, match=r"unknown key 'lazer' in the cell configuration; valid keys: cam"):
        vc.cell_config_from_mapping({"lazer": {}})
    with pytest.raises(vc.CellError, match=r"unknown key 'offset' in \[mount\]; valid keys: position, rot"):
        vc.cell_config_from_mapping({"mount": {"offset": [0, 0, 0.1]}})


def test_mapping_builds_the_same_config_as_the_dataclasses() -> None:
    """cell_config_from_mapping gives the values of the equivalent dataclass construction."""
    config = vc.cell_config_from_mapping({"camera": {"fovy_deg": 50.0}, "laser": {"tilt_deg": 4.0},
                                          "driving": "kinematic", "offscreen": [800, 600],
                                          "mount": {"position": [0.0, 0.03, 0.05]}})
    assert config.camera == vc.CameraConfig(fovy_deg=50.0)
    np.testing.assert_array_equal(config.rig.T_flange_camera[:3, 3], [0.0, 0.03, 0.05])
    np.testing.assert_array_equal(config.rig.T_flange_camera[:3, :3], np.eye(3))
    assert config.laser == vc.LaserConfig(tilt_deg=4.0)
    assert config.driving == "kinematic" and config.offscreen == (800, 600)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"driving": "teleport"}, r"^driving = 'teleport': must be one of physics, kinematic$"),
    ({"timestep": 0.0}, r"^timestep = 0\.0: must be a finite number > 0 and < 0\.05 \[s\]$"),
    ({"laser": {"tilt_deg": 75.0}}, r"^\[laser\] tilt_deg = 75\.0: must be a finite number ≥ -60 and ≤ 60 \[deg\]$"),
    ({"camera": {"width": 0}}, r"^\[camera\] width = 0: must be an integer ≥ 16 and ≤ 8192 \[px\]$"),
    ({"part": {"position": [0, 1]}}, r"^\[part\] position = \[0, 1\]: must be 3 finite numbers \[m\]$"),
])
def test_other_bad_values_are_rejected(kwargs: dict, message: str) -> None:
    """Each bad value raises CellError naming the key, the valid range and the value."""
    with pytest.raises(vc.CellError, match=message):
        vc.cell_config_from_mapping(kwargs)
