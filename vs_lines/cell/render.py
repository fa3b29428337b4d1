"""Offscreen rendering of the cell's cameras with two profiles.

=========  ===============================  ==========
profile    multisampling (anti-aliasing)     shadows
=========  ===============================  ==========
quality    ``offsamples`` = 8                on
fast       none                              off
=========  ===============================  ==========

Rendering uses ``MUJOCO_GL`` (``egl`` by default, set by :mod:`vs_lines.cell` before MuJoCo is imported).
Images are (H, W, 3) uint8, row 0 at the top; pixel (x, y) has its centre at (x, y) in the pixel coordinates
of :func:`vs_lines.geometry.intrinsics` (principal point ((W − 1)/2, (H − 1)/2)).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np

from vs_lines.cell.errors import CellError, RenderBackendError
from vs_lines.cell.frames import Cell
from vs_lines.cell.scene import EYE_CAMERA, OVERVIEW_CAMERA
from vs_lines.geometry.vectors import Array

Profile = Literal["quality", "fast"]
_SAMPLES = {"quality": 8, "fast": 0}


@dataclass
class CellRenderer:
    """A GL context and scene for one camera of a cell at one resolution and profile (close it when done)."""

    cell: Cell
    camera: str
    profile: Profile
    renderer: mujoco.Renderer
    option: mujoco.MjvOption
    lens: dict[str, Array] | None = None  #: the camera's model arrays (``cam_fovy``, ...) replaced while rendering

    def render(self, out: np.ndarray | None = None) -> np.ndarray:
        """The image of the camera at the cell's current state, (H, W, 3) uint8."""
        if self.lens is None:
            self.renderer.update_scene(self.cell.data, camera=self.camera, scene_option=self.option)
        else:  # the scene's frustum is taken from the model's camera when the scene is updated
            index = self.cell.model.camera(self.camera).id
            saved = {name: np.copy(getattr(self.cell.model, name)[index]) for name in self.lens}
            try:
                for name, value in self.lens.items():
                    getattr(self.cell.model, name)[index] = value
                self.renderer.update_scene(self.cell.data, camera=self.camera, scene_option=self.option)
            finally:
                for name, value in saved.items():
                    getattr(self.cell.model, name)[index] = value
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.profile == "quality"
        return self.renderer.render(out=out)

    def close(self) -> None:
        """Release the GL context."""
        self.renderer.close()


def _widened(cell: Cell, size: tuple[int, int]) -> dict[str, Array]:
    """The eye camera's model arrays for an image of ``size`` (width, height) [px] centred on its own, with the
    same focal length and principal-point offset in pixels: a field of view 2 atan(H / 2f) for a camera given
    by its fovy, a sensor as much larger (same pixel pitch) for one given by focal and principal pixels."""
    camera = cell.model.camera(EYE_CAMERA)
    sensor = np.asarray(cell.model.cam_sensorsize[camera.id], dtype=float)
    if sensor[1] > 0:
        pitch = sensor / np.asarray(cell.model.cam_resolution[camera.id], dtype=float)
        return {"cam_sensorsize": pitch * np.asarray(size, dtype=float)}
    focal = float(camera_intrinsics(cell)[1, 1])
    return {"cam_fovy": np.array(2.0 * math.degrees(math.atan(size[1] / 2.0 / focal)))}


def make_renderer(cell: Cell, camera: str = EYE_CAMERA, profile: Profile = "quality",
                  size: tuple[int, int] | None = None, wide: bool = False) -> CellRenderer:
    """A renderer for ``camera`` (``eye`` or ``overview``) at ``size`` = (width, height) [px] (default: the
    eye camera's configured resolution). ``wide``: the eye camera's focal length and principal point on the
    larger ``size``, the same margin on each side: the ideal image a distorting lens samples."""
    if profile not in _SAMPLES:
        raise CellError(f"render profile must be one of {tuple(_SAMPLES)}, got {profile!r}")
    if camera not in (EYE_CAMERA, OVERVIEW_CAMERA):
        raise CellError(f"camera must be one of {(EYE_CAMERA, OVERVIEW_CAMERA)}, got {camera!r}")
    width, height = size or (cell.config.camera.width, cell.config.camera.height)
    buffer = (cell.model.vis.global_.offwidth, cell.model.vis.global_.offheight)
    if width > buffer[0] or height > buffer[1]:
        raise CellError(f"image size {width}×{height} exceeds the offscreen buffer {buffer[0]}×{buffer[1]}: "
                        f"reduce it or build the cell with offscreen=({width}, {height}) or larger")
    cell.model.vis.quality.offsamples = _SAMPLES[profile]
    try:
        renderer = mujoco.Renderer(cell.model, height=height, width=width)
    except Exception as err:  # GL backends raise assorted types
        backend = os.environ.get("MUJOCO_GL", "<unset>")
        chosen = getattr(getattr(mujoco, "GLContext", None), "__module__", "none")
        raise RenderBackendError(
            f"could not create an OpenGL context ({err}); MUJOCO_GL={backend}, MuJoCo's backend: {chosen}. "
            "MuJoCo reads MUJOCO_GL when it is first imported: set it in the environment before Python "
            "starts (or import vs_lines.cell before mujoco). Use MUJOCO_GL=egl (needs libegl1 and Mesa: "
            "libegl-mesa0, libgl1-mesa-dri, libgbm1), MUJOCO_GL=osmesa (libosmesa6) or MUJOCO_GL=glfw with "
            "a display.") from err
    option = mujoco.MjvOption()
    lens = _widened(cell, (width, height)) if wide and camera == EYE_CAMERA else None
    return CellRenderer(cell=cell, camera=camera, profile=profile, renderer=renderer, option=option, lens=lens)


def camera_intrinsics(cell: Cell) -> Array:
    """K (3, 3) of the eye-in-hand camera, from its configuration (fovy and resolution, or fx, fy, cx, cy)."""
    return cell.config.camera.K
