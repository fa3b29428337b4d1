"""Tests of self-occlusion from ground truth: the rays say what the rendered image shows."""

import mujoco
import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.occlusion import arm_occlusion, hidden_points, trihedron_samples
from vs_lines.cell.snapshot import READY_Q
from vs_lines.geometry import project

#: The layout before the part moved out (the arm base at the origin, part rotated by π about z) and the start
#: configuration its sweep drew for run 44 of seed 0: the arm had switched shoulders and its upper arm stood
#: between the camera and the junction.
FORMER_PART = vc.PartConfig(position=np.array([0.70, 0.50, 0.10]))
FOLDED_Q = np.array([-2.152, -2.418, 1.648, 0.107, -1.394, -3.044])


@pytest.fixture(scope="module")
def former_cell() -> vc.Cell:
    return vc.make_cell(vc.CellConfig(part=FORMER_PART))


def test_arm_in_front_of_the_junction_is_found_and_named(former_cell: vc.Cell) -> None:
    """The folded arm hides all of edge x and the junction; the message names the upper arm."""
    vc.set_joint_positions(former_cell, FOLDED_Q)
    occlusion = arm_occlusion(former_cell)
    assert occlusion.occluded and occlusion.junction_hidden and occlusion.hidden[0] == 1.0
    assert occlusion.bodies == ("ur5/upper_arm_link",)
    assert occlusion.describe().startswith("the arm (ur5/upper_arm_link) hides 100 % of edge x")


def test_nothing_is_hidden_at_the_default_view() -> None:
    """At the default taught view the arm hides none of the seams and not the junction."""
    config = vc.CellConfig()
    cell = vc.make_cell(config)
    vc.set_joint_positions(cell, vr.solve_ik(vr.load_robot(config.rig), vc.default_desired_pose(config), READY_Q))
    occlusion = arm_occlusion(cell)
    assert not occlusion.occluded and occlusion.describe() == ""
    np.testing.assert_array_equal(occlusion.hidden, np.zeros(3))


def test_hidden_samples_are_those_the_image_shows_covered_by_the_arm(former_cell: vc.Cell) -> None:
    """Segmentation render: a sample the rays call hidden shows an arm geom at its pixel, a visible one does
    not (≥ 95 % agreement: a sample on the arm's silhouette may fall either way)."""
    vc.set_joint_positions(former_cell, FOLDED_Q)
    points = trihedron_samples(former_cell, per_edge=40)
    in_image, hidden, _ = hidden_points(former_cell, points)
    T_camera_world = np.linalg.inv(vc.camera_pose(former_cell))
    pixels = np.rint(project(vc.camera_intrinsics(former_cell),
                             points[in_image] @ T_camera_world[:3, :3].T + T_camera_world[:3, 3])).astype(int)
    renderer = vc.make_renderer(former_cell, profile="fast")
    try:
        renderer.renderer.enable_segmentation_rendering()
        segmentation = renderer.render()  # (H, W, 2): object id, object type
    finally:
        renderer.close()
    width, height = former_cell.config.camera.width, former_cell.config.camera.height
    x, y = np.clip(pixels[:, 0], 0, width - 1), np.clip(pixels[:, 1], 0, height - 1)
    ids, types = segmentation[y, x, 0], segmentation[y, x, 1]
    on_arm = (types == mujoco.mjtObj.mjOBJ_GEOM) & (former_cell.model.geom_group[np.maximum(ids, 0)] == 1)
    assert hidden[in_image].sum() >= 20 and (~hidden[in_image]).sum() >= 20  # both kinds are tested
    assert np.mean(on_arm == hidden[in_image]) >= 0.95
