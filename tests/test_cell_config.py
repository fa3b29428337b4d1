"""Tests of the cell configuration: bad values get clear errors naming the value and the valid range."""

import numpy as np
import pytest

from vs_lines import cell as vc


def test_negative_fovy_names_the_key_value_and_range() -> None:
    """camera.fovy_deg = -10 is rejected with its valid range (0, 180)."""
    with pytest.raises(vc.CellError, match=r"camera\.fovy_deg must be in \(0, 180\), got -10"):
        vc.CameraConfig(fovy_deg=-10)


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
    message = r"part\.position \[2\.0, 0\.5, 0\.1\] m puts the camera .* 1\.7\d\d m .* within 0\.994 m"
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
    ({"driving": "teleport"}, r"driving must be one of \('physics', 'kinematic'\), got 'teleport'"),
    ({"timestep": 0.0}, r"cell\.timestep must be in \(0, 0\.05\), got 0\.0"),
    ({"laser": {"tilt_deg": 75.0}}, r"laser\.tilt_deg must be in \[-60, 60\] degrees, got 75\.0"),
    ({"camera": {"width": 0}}, r"camera\.width must be an integer in \[1, 8192\] px, got 0"),
])
def test_other_bad_values_are_rejected(kwargs: dict, message: str) -> None:
    """Each bad value raises CellError naming the key, the valid range and the value."""
    with pytest.raises(vc.CellError, match=message):
        vc.cell_config_from_mapping(kwargs)
