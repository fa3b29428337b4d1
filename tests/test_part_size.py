"""[part] plate_size and thickness: the cell's plates, its ground truth and the scenario's checks."""

import mujoco
import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines.config.scenario import scenario_from_dict
from vs_lines.errors import ScenarioError
from vs_lines.loop.setups import cell_config

BASE = {"desired": {"distance": 0.6, "view_direction": [-1, -1, -1], "up": [0, 0, 1]},
        "initial": {"translation": [0, 0, 0], "rotation_vector": [0, 0, 0]}}


def _down(cell: vc.Cell, x: float, y: float) -> float:
    """[m] from 0.3 m above the part-frame point (x, y, 0) straight down to the first part geom."""
    T = cell.config.part.T_world_part
    geom = np.zeros(1, np.int32)
    return mujoco.mj_ray(cell.model, cell.data, T[:3, :3] @ [x, y, 0.3] + T[:3, 3], T[:3, :3] @ [0.0, 0.0, -1.0],
                         np.array([1, 0, 0, 0, 0, 0], np.uint8), 1, -1, geom)


def test_plate_size_and_thickness_shape_the_cells_plates_and_its_truth():
    scenario = scenario_from_dict({**BASE, "part": {"plate_size": 0.3, "thickness": 0.01}})
    config = cell_config(scenario)
    assert config.part.plate_size == 0.3 and config.scene.plate_thickness == 0.01
    cell = vc.make_cell(config)
    assert _down(cell, 0.28, 0.1) == pytest.approx(0.3, abs=1e-9)  # on the floor plate
    assert _down(cell, 0.32, 0.1) > 0.31 - 1e-9  # beyond its edge: the fixture under the 10 mm plate, or nothing
    truth = vc.ground_truth(cell)
    np.testing.assert_allclose(np.linalg.norm(truth.edge_ends - truth.junction, axis=1), 0.3, atol=1e-12)


def test_thickness_is_set_once_and_plate_size_is_validated():
    with pytest.raises(ScenarioError, match="keep one"):
        cell_config(scenario_from_dict({**BASE, "part": {"thickness": 0.01}, "scene": {"plate_thickness": 0.02}}))
    with pytest.raises(ScenarioError, match="thickness"):
        scenario_from_dict({**BASE, "part": {"thickness": 0.2}})
    with pytest.raises(ScenarioError, match="plate_size"):
        cell_config(scenario_from_dict({**BASE, "part": {"plate_size": 3.0}}))
