"""``vs-lines snapshot``: the eye-in-hand view at the default desired pose and an overview of the cell, as
PNG files. Here in ``servo`` because it needs both the cell (MuJoCo) and the arm's inverse kinematics
(Pinocchio), which never import each other."""

from __future__ import annotations

import dataclasses
import pathlib

from vs_lines.cell.config import CellConfig
from vs_lines.cell.errors import CellError
from vs_lines.cell.render import make_renderer
from vs_lines.cell.scene import EYE_CAMERA, OVERVIEW_CAMERA
from vs_lines.cell.state import make_cell, set_joint_positions
from vs_lines.cell.views import default_desired_pose
from vs_lines.geometry.vectors import Array
from vs_lines.model.scenery import scene_preset
from vs_lines.robot import load_robot, solve_ik
from vs_lines.vision.image import write_png


def write_snapshots(out_dir: pathlib.Path, config: CellConfig | None = None, scene: str | None = None,
                    T_part_camera: Array | None = None) -> dict[str, pathlib.Path]:
    """Write ``camera.png`` (the eye-in-hand view from ``T_part_camera`` (4, 4), a scenario's taught pose,
    default: the cell's default desired pose; the camera's resolution) and ``cell.png`` (overview, same size)
    into ``out_dir`` (created if needed) of the cell ``config`` (default: the built-in one, around it the
    ``scene`` preset if given); returns {name: path}."""
    config = config or CellConfig()
    if scene is not None:
        config = dataclasses.replace(config, scene=scene_preset(scene))
    cell = make_cell(config)
    robot = load_robot(config.rig)
    view = default_desired_pose(config) if T_part_camera is None else config.part.T_world_part @ T_part_camera
    set_joint_positions(cell, solve_ik(robot, view, robot.ready_q))
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {}
    for name, camera in (("camera", EYE_CAMERA), ("cell", OVERVIEW_CAMERA)):
        # quality, not [cell] render's default: a picture for people, taken in one render, multisampled and
        # shadowed (progressive's single render() is one sample a pixel, without shadows)
        renderer = make_renderer(cell, camera=camera, profile="quality")
        try:
            image = renderer.render()
        finally:
            renderer.close()
        path = out_dir / f"{name}.png"
        if not write_png(path, image):
            raise CellError(f"could not write {path}: check that the folder is writable")
        paths[name] = path
    return paths
