"""The shop-floor scene (``[scene] preset = "shop"``): it builds and renders, its plates have thickness and its
seams tack welds, its distractors are where they are meant to be, the torch is out of the image and covered by
the self-occlusion rays, the vision tracks through it without swaps, and the cell's closed loop converges in it."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.occlusion import hidden_points
from vs_lines.cell.shop import MARKER_PREFIX, TACK_PREFIX, marker_segments
from vs_lines.cell.spot_marker import SPOT_RINGS
from vs_lines.cell.torch import TCP_SITE, TORCH_BODY, T_camera_tcp, view_margin_deg
from vs_lines.config.scenario import load_scenario
from vs_lines.errors import ScenarioError
from vs_lines.loop.run_cell import teach_and_servo
from vs_lines.loop.setups import cell_config, cell_loop
from vs_lines.model.arm import READY_Q
from vs_lines.model.scenery import scene_preset
from vs_lines.vision import Tracker

SHOP = vc.CellConfig(scene=scene_preset("shop"))


@pytest.fixture(scope="module")
def shop() -> tuple[vc.Cell, vr.RobotModel]:
    """The shop cell with the arm at the default taught view."""
    cell, robot = vc.make_cell(SHOP), vr.load_robot(SHOP.rig)
    vc.set_joint_positions(cell, vr.solve_ik(robot, vc.default_desired_pose(SHOP), READY_Q))
    return cell, robot


def geom_names(model: mujoco.MjModel) -> list[str]:
    return [model.geom(i).name for i in range(model.ngeom)]


def test_presets_and_overrides() -> None:
    """The shop preset sets every item; a key overrides its preset; a bad preset names the choices."""
    assert scene_preset() == vc.CellConfig().scene and not scene_preset().torch
    assert scene_preset("shop", tack_welds=1).tack_welds == 1 and scene_preset("shop").marker_lines == 3
    with pytest.raises(ScenarioError, match="one of clean, shop"):
        scene_preset("factory")
    assert cell_config(load_scenario("translation").with_scene("shop")).scene == SHOP.scene


def test_clean_is_the_former_cell() -> None:
    """The clean preset adds nothing: the same geoms (the laser spot's rings counted as one), lights and textures
    as the cell always had."""
    model = vc.make_cell().model
    assert (model.ngeom - (SPOT_RINGS - 1), model.nlight, model.ntex) == (16, 2, 1)
    assert not any(name.startswith(("torch", "table", "clutter", "lamp", "hall")) for name in geom_names(model))


def test_shop_model_has_thick_plates_tack_welds_and_distractors(shop) -> None:
    """Plates 12 mm thick, 3 tack welds per seam lying on it, 3 marker lines per plate at least 5 cm from the
    seam they run along, and the table, lamps, clutter and torch."""
    model = shop[0].model
    names = geom_names(model)
    for plate, normal in (("plate_floor", 2), ("plate_wall_x", 1), ("plate_wall_y", 0)):
        assert model.geom("part/" + plate).size[normal] == pytest.approx(0.006)
    tacks = [n for n in names if n.startswith("part/" + TACK_PREFIX)]
    assert len(tacks) == 9
    for name in tacks:  # on its seam: the two other coordinates are a couple of millimetres
        seam = "xyz".index(name[-2])
        assert np.all(np.abs(np.delete(model.geom(name).pos, seam)) < 3e-3)
    assert sum(n.startswith("part/" + MARKER_PREFIX) for n in names) == 9
    for normal, start, end, _ in marker_segments(SHOP.scene, vc.EDGE_LENGTH):
        across = np.flatnonzero((start == end) & (np.arange(3) != normal))[0]
        assert start[across] >= 0.05
    for prefix, count in (("table_", 5), ("lamp", 8), ("clutter_", 11), ("torch_", 5), ("hall_", 5)):
        assert sum(n.startswith(prefix) for n in names) >= count, prefix
    assert model.nlight == 3 and model.ntex >= 7


def test_shop_renders_three_plates_with_texture(shop) -> None:
    """The eye-in-hand view shows three plate shades, the primer and mill scale vary within each plate (the
    clean plates are flat), and nothing of the torch."""
    renderer = vc.make_renderer(shop[0], profile="fast")
    try:
        image = renderer.render().astype(float).mean(axis=2)
        renderer.renderer.enable_segmentation_rendering()
        segmentation = renderer.render()
    finally:
        renderer.close()
    patches = [image[60:120, 120:200], image[60:120, 440:520], image[400:460, 280:360]]  # walls x, y, floor
    means = [p.mean() for p in patches]
    assert min(abs(a - b) for a, b in ((means[0], means[1]), (means[1], means[2]), (means[0], means[2]))) > 30
    assert np.std(image[380:470, 200:280]) > 1.0
    model = shop[0].model
    torch = model.body(TORCH_BODY).id
    geoms = segmentation[..., 0][segmentation[..., 1] == mujoco.mjtObj.mjOBJ_GEOM]
    assert not np.any(model.geom_bodyid[geoms] == torch)


def test_tcp_is_the_torch_tip_aimed_at_the_junction(shop) -> None:
    """The ``tcp`` site is T_world_camera · T_camera_tcp, its z axis passes through the junction of the default
    view, and the torch stays over 3° below the image of the 60° lens."""
    cell = shop[0]
    T_world_tcp = vc.camera_pose(cell) @ T_camera_tcp()
    site = cell.model.site(TCP_SITE).id
    np.testing.assert_allclose(cell.data.site_xpos[site], T_world_tcp[:3, 3], atol=1e-12)
    np.testing.assert_allclose(cell.data.site_xmat[site].reshape(3, 3), T_world_tcp[:3, :3], atol=1e-12)
    to_junction = vc.part_pose(cell)[:3, 3] - T_world_tcp[:3, 3]
    assert np.linalg.norm(np.cross(to_junction, T_world_tcp[:3, 2])) < 1e-9
    assert view_margin_deg(60.0) > 3.0 and view_margin_deg(120.0) < 0.0


def test_self_occlusion_rays_see_the_torch() -> None:
    """With a 120° lens the torch is in the image: points beyond its tip are hidden, by the torch's body."""
    config = vc.CellConfig(camera=vc.CameraConfig(fovy_deg=120.0), scene=SHOP.scene)
    cell = vc.make_cell(config)
    vc.set_joint_positions(cell, vr.solve_ik(vr.load_robot(config.rig), vc.default_desired_pose(config), READY_Q))
    T = vc.camera_pose(cell)
    tip = T[:3, :3] @ T_camera_tcp()[:3, 3]  # world offset of the tip from the optical centre
    beyond = T[:3, 3] + np.outer([1.5, 2.0, 3.0], tip - 0.01 * tip / np.linalg.norm(tip))
    seen, hidden, geoms = hidden_points(cell, beyond)
    assert seen.all() and hidden.all()
    assert set(cell.model.geom_bodyid[geoms]) == {cell.model.body(TORCH_BODY).id}


def test_the_arm_and_torch_stay_out_of_the_view_along_sweep_paths() -> None:
    """Over 15 starts of a complex sweep and their paths back to the taught pose, in the shop cell, neither the
    arm nor the torch hides anything of the trihedron."""
    from test_cell_occlusion import arm_hides_along_paths

    assert arm_hides_along_paths(SHOP, runs=15) == {}


def test_vision_tracks_through_the_shop_scene_without_swaps(shop) -> None:
    """Along a smooth joint path between two views 20 cm apart, every frame is measured, no edge takes another's
    identity or a marker line's place (h within 0.2° of the truth), and the median h error is below 0.03°."""
    cell, robot = shop
    K = vc.camera_intrinsics(cell)
    T0 = vc.default_desired_pose(SHOP)
    T1 = vc.view_of_part(SHOP, 0.45, (-1.0, -0.7, -0.8), (0.2, 0.0, 1.0))
    q0, q1 = vr.solve_ik(robot, T0, READY_Q), vr.solve_ik(robot, T1, READY_Q)
    renderer, tracker, errors = vc.make_renderer(cell, profile="quality"), Tracker(K), []
    try:
        for s in np.linspace(0.0, 1.0, 25):
            vc.set_joint_positions(cell, q0 + s * (q1 - q0))
            result = tracker.track(renderer.render())
            assert result.ok, result.message
            truth = np.array([edge.h for edge in vc.ground_truth(cell).edges])
            errors.append(np.degrees(np.arccos(np.clip(np.sum(result.features.h * truth, axis=1), -1, 1))))
    finally:
        renderer.close()
    errors = np.array(errors)
    assert errors.max() < 0.2 and np.median(errors) < 0.03


def test_translation_converges_in_the_shop_scene() -> None:
    """`translation` with ``[scene] preset = "shop"`` reaches the taught pose within 0.5 mm and 0.05°."""
    scenario = load_scenario("translation").with_scene("shop")
    run = teach_and_servo(scenario, cell_loop(scenario))
    assert run.config.scene.preset == "shop"
    assert run.result.status == "converged", run.result.message
    assert run.result.translation_error_m < 0.5e-3 and np.degrees(run.result.rotation_error_rad) < 0.05


def test_scene_options_of_the_command_line(tmp_path, capsys) -> None:
    """`snapshot --scene shop` writes both views; `--scene` on a kinematic sweep or run, and `--imaging` on a
    kinematic run, are bad input (exit 2)."""
    from vs_lines.cli import main

    assert main(["snapshot", "--scene", "shop", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "camera.png").is_file() and (tmp_path / "cell.png").is_file()
    assert main(["sweep", "--scene", "shop", "--runs", "1", "--results", str(tmp_path / "r.jsonl")]) == 2
    assert main(["run", "--sim", "kinematic", "--scene", "shop"]) == 2
    assert "the scene is the cell's" in capsys.readouterr().err
    assert main(["run", "--sim", "kinematic", "--imaging", "harsh"]) == 2
    assert "--imaging harsh: the image formation is the cell camera's" in capsys.readouterr().err
