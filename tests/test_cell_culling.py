"""Culling (vs_lines/cell/culling.py): the geoms wholly outside the eye's frustum are left out of its scene,
and the image is the same pixel for pixel (issue 28: render only what the camera can see, the images the
same images); with shadows or a mirror nothing is culled."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines.cell import culling, render
from vs_lines.geometry.se3 import make_pose, so3_exp
from vs_lines.model.imaging import PRESETS, Imaging
from vs_lines.model.scenery import scene_preset
from vs_lines.plants import cell_run


def _camera(near: float = 0.1, half_height: float = 0.05) -> SimpleNamespace:
    """A scene camera at the origin looking along +x, z up: a near plane 0.1 m away, ±0.05 m high."""
    return SimpleNamespace(pos=np.zeros(3), forward=np.array([1.0, 0.0, 0.0]), up=np.array([0.0, 0.0, 1.0]),
                           frustum_near=near, frustum_far=50.0, frustum_bottom=-half_height,
                           frustum_top=half_height, frustum_width=0.0, frustum_center=0.0)


def test_a_sphere_is_culled_only_when_wholly_outside_the_frustum():
    """640×480, fovy ≈ 53°: a sphere ahead is kept, one behind or beside the view is culled, and one whose
    centre is outside but which reaches in is kept; the radius counts."""
    centres = np.array([[2.0, 0, 0], [-2.0, 0, 0], [2.0, 5.0, 0], [2.0, 0, -3.0], [2.0, 1.6, 0], [2.0, 1.6, 0]])
    radii = np.array([0.1, 0.1, 0.1, 0.1, 0.1, 0.5])
    # at 2 m the view's half width is 2 × 0.05 / 0.1 × 640 / 480 = 1.33 m: a centre 1.6 m off with r 0.1 is out,
    # with r 0.5 it reaches in
    kept = culling.visible_geoms(_camera(), 640, 480, centres, radii)
    assert kept.tolist() == [True, False, False, False, False, True]


@pytest.mark.parametrize(("profile", "distortion"), [("progressive", None), ("fast", PRESETS["harsh"]["distortion"])])
def test_culled_renders_are_pixel_identical_on_the_shop_floor(profile, distortion, monkeypatch):
    """The shop scene from the taught pose and from two others, with and without culling (the wide render of
    a distorting lens included): every pixel the same, and geoms were left out."""
    config = vc.CellConfig(scene=scene_preset("shop"), offscreen=(1024, 768))
    session = cell_run.open_session(config, profile, Imaging(distortion=distortion) if distortion else Imaging())
    renderer = session.camera.renderer
    try:
        for rotation, translation in (([0, 0, 0], [0, 0, 0]), ([0.25, -0.3, 0.0], [0.05, 0, 0]),
                                      ([-0.3, 0.2, -0.5], [0.1, 0.05, -0.1])):
            cell_run.go_to(session, vc.default_desired_pose(config)
                           @ make_pose(so3_exp(np.array(rotation, float)), np.array(translation, float)))
            monkeypatch.setattr(render, "cullable", culling.cullable)
            culled = renderer.render_still()
            drawn = renderer.renderer.scene.ngeom
            monkeypatch.setattr(render, "cullable", lambda model, shadows: False)
            whole = renderer.render_still()
            assert renderer.renderer.scene.ngeom > drawn  # something was culled
            assert np.array_equal(culled, whole)
    finally:
        session.renderer.close()


def test_nothing_is_culled_with_shadows_or_a_mirror():
    """The quality profile draws shadows (a geom out of view may cast one into it); a reflective material
    shows what is behind the camera: then the scene keeps every geom."""
    config = vc.CellConfig(scene=scene_preset("shop"))
    cell = vc.make_cell(config)
    assert culling.cullable(cell.model, shadows=False)
    assert not culling.cullable(cell.model, shadows=True)
    cell.model.mat_reflectance[0] = 0.3
    assert not culling.cullable(cell.model, shadows=False)


def test_the_frustum_tested_is_the_one_drawn():
    """MuJoCo's scene holds two eyes ±ipd/2 apart along the camera's x axis even in mono; a mono render draws
    with their average, the camera itself: culling with one eye cut the laser spot at the edge of the weld's
    close-up view (3.4 cm off at 7 cm), so the camera tested must be the eye camera's own pose."""
    config = vc.CellConfig()
    session = cell_run.open_session(config, "fast", Imaging())
    try:
        cell_run.go_to(session, vc.default_desired_pose(config))
        renderer = session.camera.renderer
        renderer.render()
        scene, cell = renderer.renderer.scene, session.cell
        camera = culling.drawn_camera(scene)
        index = cell.model.camera(renderer.camera).id
        np.testing.assert_allclose(camera.pos, cell.data.cam_xpos[index], atol=1e-6)
        np.testing.assert_allclose(camera.forward, -cell.data.cam_xmat[index].reshape(3, 3)[:, 2], atol=1e-6)
        assert np.linalg.norm(np.asarray(scene.camera[0].pos) - cell.data.cam_xpos[index]) > 0.01  # one eye is off
    finally:
        session.renderer.close()
