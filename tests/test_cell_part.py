"""Moving the part in the cell: what a misplaced part looks like to the simulator's truth."""

import numpy as np

from vs_lines import cell as vc
from vs_lines.geometry.se3 import make_pose, so3_exp


def test_move_part_puts_the_part_frame_and_its_seams_where_asked():
    cell = vc.make_cell(vc.CellConfig())
    before = vc.ground_truth(cell)
    T = vc.part_pose(cell) @ make_pose(so3_exp(np.array([0.0, 0.05, 0.02])), np.array([0.03, -0.02, 0.01]))
    vc.move_part(cell, T)
    np.testing.assert_allclose(vc.part_pose(cell), T, atol=1e-12)
    after = vc.ground_truth(cell)
    T_camera_world = np.linalg.inv(after.T_world_camera)
    np.testing.assert_allclose(after.junction, T_camera_world[:3, :3] @ T[:3, 3] + T_camera_world[:3, 3], atol=1e-12)
    assert np.linalg.norm(after.junction - before.junction) > 0.02
    np.testing.assert_allclose(after.T_world_camera, before.T_world_camera)  # the arm did not move
