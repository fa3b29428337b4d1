"""Offscreen rendering of the cell's cameras with three profiles.

============  ===================================================================  ==========
profile       anti-aliasing                                                        shadows
============  ===================================================================  ==========
quality       multisampling, ``offsamples`` = 8                                    on
fast          none: each pixel samples its centre                                  off
progressive   8 samples over frames: each render samples its pixels at the next   off
              sub-pixel offset of :data:`JITTER`; the frames of a view held still
              (moved < :data:`STILL_PX` since the first) are averaged, the last 8
============  ===================================================================  ==========

``progressive`` costs one render without multisampling per frame (on this project's CPU renderer, Mesa
llvmpipe, about a third of the quality profile's: 5.4 against 16.2 ms in the loop) and gives a held view
8-sample anti-aliasing, box-filtered over the pixel like a sensor's area: the vision's sub-pixel edges and spot come
from that (without it the edge of a seam along a pixel column is only known to ±½ px). A moving camera gets
each render alone, one sample per pixel, as the fast profile; :meth:`CellRenderer.render_still` takes all 8
samples at once for a view the arm holds (teaching's poses).

Every profile draws the opaque geoms with planes last (:func:`draw_planes_last`): the floor behind the part
then fails the depth test before it is shaded; the image is the same pixel for pixel, the fast render half the
work. The scene flags for reflection, skybox and haze are left on: MuJoCo draws them only where the cell has a
reflective material, a skybox texture or an infinite plane, and switching them off changed neither the image
nor the time measurably.

All GL calls run in one thread of the renderer's own (an EGL context is current in one thread):
:meth:`CellRenderer.render_async` copies the cell's state into the scene in the caller's thread and draws in
that one, which releases the GIL, so the caller can work on the previous frame meanwhile.

Rendering uses ``MUJOCO_GL`` (``egl`` by default, set by :mod:`vs_lines.cell` before MuJoCo is imported).
Images are (H, W, 3) uint8, row 0 at the top; pixel (x, y) has its centre at (x, y) in the pixel coordinates
of :func:`vs_lines.geometry.intrinsics` (principal point ((W − 1)/2, (H − 1)/2)).
"""

from __future__ import annotations

import copy
import functools
import math
import os
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field

import mujoco
import numpy as np

from vs_lines import settings
from vs_lines.cell.culling import HIDDEN_GROUP, cullable, drawn_camera, visible_geoms
from vs_lines.cell.errors import CellError, RenderBackendError
from vs_lines.cell.frames import Cell
from vs_lines.cell.scene import EYE_CAMERA, OVERVIEW_CAMERA
from vs_lines.geometry.vectors import Array

Profile = settings.Profile
PROFILES: tuple[str, ...] = tuple(settings.RENDER.choices or ())
_SAMPLES = {"quality": 8, "fast": 0, "progressive": 0}
#: Sub-pixel sample offsets (dx, dy) [px] of the progressive profile, one per frame: x_k = (k + ½)/8 − ½,
#: y_k = ((3k mod 8) + ½)/8 − ½, a lattice with 8 distinct columns and rows, so an edge along a pixel row or
#: column is resolved to ⅛ px; both means are 0.
JITTER = np.column_stack([(np.arange(8) + 0.5) / 8 - 0.5, ((3 * np.arange(8)) % 8 + 0.5) / 8 - 0.5])
#: A progressive view is held still while no point nearer than :data:`STILL_DEPTH_M` has moved by more than
#: this in the image since the first frame averaged [px].
STILL_PX = 1.0
#: Nearest depth the still test accounts for [m] (the vision works from 0.35 m).
STILL_DEPTH_M = 0.3


def draw_planes_last(scene: mujoco.MjvScene) -> None:
    """Swap each plane of ``scene`` behind the other geoms: MuJoCo draws opaque geoms in scene order, and the
    floor, drawn first, was shaded everywhere before the part in front of it overdrew it. Opaque geoms give
    the same image in any order (the depth test); transparent ones MuJoCo sorts itself."""
    last = scene.ngeom - 1
    geoms = scene.geoms
    for index in range(scene.ngeom - 1, -1, -1):
        if geoms[index].type != mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        while last > index and geoms[last].type == mujoco.mjtGeom.mjGEOM_PLANE:
            last -= 1
        if last <= index:
            continue
        plane, other = copy.copy(geoms[index]), copy.copy(geoms[last])
        _assign(geoms[index], other)
        _assign(geoms[last], plane)
        last -= 1


_GEOM_FIELDS = tuple(name for name in dir(mujoco.MjvGeom) if not name.startswith("_"))


def _assign(target: mujoco.MjvGeom, source: mujoco.MjvGeom) -> None:
    """Copy every field of ``source`` into ``target`` (the scene's geoms are views, not replaceable)."""
    for name in _GEOM_FIELDS:
        value = getattr(source, name)
        if isinstance(value, np.ndarray):
            getattr(target, name)[...] = value
        else:
            setattr(target, name, value)


def shift_samples(scene: mujoco.MjvScene, offset: Array, width: int, height: int) -> None:
    """Move where the next draw samples each pixel by ``offset`` (dx, dy) [px] (x right, y down): the frustum's
    window on the near plane shifts by that many pixels (each ``2 frustum_width / W`` wide and
    ``(top − bottom) / H`` high; MuJoCo gives a fovy camera a zero width, meaning square pixels)."""
    for camera in scene.camera:
        pixel_h = (camera.frustum_top - camera.frustum_bottom) / height
        if camera.frustum_width <= 0.0:
            camera.frustum_width = 0.5 * pixel_h * width
        pixel_w = 2.0 * camera.frustum_width / width
        camera.frustum_center += float(offset[0]) * pixel_w
        camera.frustum_bottom -= float(offset[1]) * pixel_h
        camera.frustum_top -= float(offset[1]) * pixel_h


class _Accumulator:
    """The progressive profile's frames of one held view: the last ``len(JITTER)`` renders and their sum
    (in place, a new array for each average only: 1.9 ms a frame where temporaries took 5.2, measured)."""

    def __init__(self) -> None:
        self.frames: deque[np.ndarray] = deque()
        self.total: np.ndarray | None = None
        self.scratch: np.ndarray | None = None

    def add(self, image: np.ndarray, restart: bool = False) -> np.ndarray:
        """Average ``image`` (H, W, 3) uint8 with the frames of this view, at most ``len(JITTER)``, rounded
        (``restart``: a new view, nothing to average with)."""
        if restart or self.total is None or self.total.shape != image.shape:
            self.frames.clear()
            self.total = image.astype(np.uint16)
            self.scratch = np.empty_like(self.total)
        else:
            if len(self.frames) == len(JITTER):
                np.subtract(self.total, self.frames.popleft(), out=self.total, casting="unsafe")
            np.add(self.total, image, out=self.total, casting="unsafe")
        self.frames.append(image)
        count = len(self.frames)
        if count == 1:
            return image
        assert self.scratch is not None
        np.add(self.total, count // 2, out=self.scratch)
        if count & (count - 1) == 0:  # 2, 4, 8 frames: a shift
            np.right_shift(self.scratch, count.bit_length() - 1, out=self.scratch)
        else:
            np.floor_divide(self.scratch, count, out=self.scratch)
        average = np.empty_like(image)
        np.copyto(average, self.scratch, casting="unsafe")
        return average


@dataclass
class CellRenderer:
    """A GL context and scene for one camera of a cell at one resolution and profile (close it when done)."""

    cell: Cell
    camera: str
    profile: Profile
    renderer: mujoco.Renderer
    option: mujoco.MjvOption
    lens: dict[str, Array] | None = None  #: the camera's model arrays (``cam_fovy``, ...) replaced while rendering
    gl: ThreadPoolExecutor | None = None  #: the thread every GL call runs in
    last_draw_ms: float = 0.0  #: how long the last draw took in the GL thread (with its averaging) [ms]
    _pending: Future[np.ndarray] | None = field(default=None, repr=False)
    _frames: _Accumulator = field(default_factory=_Accumulator, repr=False)
    _anchor: tuple[Array, Array] | None = field(default=None, repr=False)  #: camera pose of the view averaged
    _sample: int = field(default=0, repr=False)  #: index of the next progressive offset

    def render(self, out: np.ndarray | None = None) -> np.ndarray:
        """The image of the camera at the cell's current state, (H, W, 3) uint8."""
        image = self.render_async().result()
        if out is None:
            return image
        out[...] = image
        return out

    def render_async(self) -> Future[np.ndarray]:
        """Take the cell's current state now and draw it in the GL thread: the future's result is the image.
        The cell may change meanwhile (the state is in the scene); the next call waits for this draw."""
        self._wait()
        self._update_scene()
        if self.profile != "progressive":
            return self._submit(self.renderer.render)
        restart = self._moved()
        return self._submit(self._jittered(), functools.partial(self._frames.add, restart=restart))

    def render_still(self) -> np.ndarray:
        """The image of a view the arm holds: progressive takes its 8 samples now (a camera waiting for its
        image to settle); the other profiles render once (through :meth:`render`)."""
        if self.profile != "progressive":
            return self.render()
        self._wait()
        self._anchor = None
        image = np.empty(0, np.uint8)
        for _ in range(len(JITTER)):
            image = self.render_async().result()
        return image

    def close(self) -> None:
        """Release the GL context and its thread."""
        if self.gl is None:
            self.renderer.close()
            return
        self._wait()
        self.gl.submit(self.renderer.close).result()
        self.gl.shutdown()

    def _update_scene(self) -> None:
        """The cell's current state into the scene (CPU only: no GL), planes drawn last; without shadows, the
        geoms wholly outside the view left out (:mod:`vs_lines.cell.culling`: the same image, fewer vertices)."""
        self._fill_scene()
        shadows = self.profile == "quality"
        model = self.cell.model
        if cullable(model, shadows):
            hidden = ~visible_geoms(drawn_camera(self.renderer.scene), self.renderer.width, self.renderer.height,
                                    self.cell.data.geom_xpos, model.geom_rbound) & (model.geom_rbound > 0.0)
            if hidden.any():  # planes (rbound 0: unbounded) are always drawn
                groups = model.geom_group.copy()
                model.geom_group[hidden] = HIDDEN_GROUP
                try:
                    self._fill_scene()
                finally:
                    model.geom_group[:] = groups
        scene = self.renderer.scene
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows
        draw_planes_last(scene)

    def _fill_scene(self) -> None:
        """MuJoCo's scene update from the cell's state, with the wide frustum of a distorting lens."""
        if self.lens is None:
            self.renderer.update_scene(self.cell.data, camera=self.camera, scene_option=self.option)
            return
        index = self.cell.model.camera(self.camera).id  # the scene's frustum is the model camera's
        saved = {name: np.copy(getattr(self.cell.model, name)[index]) for name in self.lens}
        try:
            for name, value in self.lens.items():
                getattr(self.cell.model, name)[index] = value
            self.renderer.update_scene(self.cell.data, camera=self.camera, scene_option=self.option)
        finally:
            for name, value in saved.items():
                getattr(self.cell.model, name)[index] = value

    def _jittered(self) -> Callable[[], np.ndarray]:
        """Shift the scene's samples to the next offset of :data:`JITTER`; the draw for the GL thread."""
        shift_samples(self.renderer.scene, JITTER[self._sample % len(JITTER)], self.renderer.width,
                      self.renderer.height)
        self._sample += 1
        return self.renderer.render

    def _moved(self) -> bool:
        """Whether the camera left the view being averaged (by :data:`STILL_PX`); if so it starts a new one."""
        index = self.cell.model.camera(self.camera).id
        position = self.cell.data.cam_xpos[index].copy()
        rotation = self.cell.data.cam_xmat[index].reshape(3, 3).copy()
        anchor, self._anchor = self._anchor, (position, rotation)
        if anchor is None:
            return True
        glcam = self.renderer.scene.camera[0]
        focal_px = self.renderer.height * glcam.frustum_near / (glcam.frustum_top - glcam.frustum_bottom)
        cosine = (np.trace(anchor[1].T @ rotation) - 1.0) / 2.0
        angle = math.acos(min(1.0, max(-1.0, cosine)))
        motion_px = focal_px * (angle + float(np.linalg.norm(position - anchor[0])) / STILL_DEPTH_M)
        if motion_px <= STILL_PX:
            self._anchor = anchor
            return False
        return True

    def _submit(self, draw: Callable[[], np.ndarray],
                then: Callable[[np.ndarray], np.ndarray] | None = None) -> Future[np.ndarray]:
        """Run ``draw`` (and ``then`` on its image) in the GL thread, timed into :attr:`last_draw_ms`."""

        def job() -> np.ndarray:
            start = time.perf_counter()
            image = draw()
            if then is not None:
                image = then(image)
            self.last_draw_ms = (time.perf_counter() - start) * 1e3
            return image

        if self.gl is None:
            future: Future[np.ndarray] = Future()
            future.set_result(job())
        else:
            future = self.gl.submit(job)
        self._pending = future
        return future

    def _wait(self) -> None:
        """Until the GL thread is done with the scene."""
        if self._pending is not None:
            self._pending.result()
            self._pending = None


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


def make_renderer(cell: Cell, camera: str = EYE_CAMERA, profile: Profile = settings.RENDER.default,
                  size: tuple[int, int] | None = None, wide: bool = False) -> CellRenderer:
    """A renderer for ``camera`` (``eye`` or ``overview``) with ``profile`` (default: ``[cell] render``'s) at
    ``size`` = (width, height) [px] (default: the eye camera's configured resolution). ``wide``: the eye
    camera's focal length and principal point on the larger ``size``, the same margin on each side: the ideal
    image a distorting lens samples."""
    if profile not in _SAMPLES:
        raise CellError(f"render profile must be one of {PROFILES}, got {profile!r}")
    if camera not in (EYE_CAMERA, OVERVIEW_CAMERA):
        raise CellError(f"camera must be one of {(EYE_CAMERA, OVERVIEW_CAMERA)}, got {camera!r}")
    width, height = size or (cell.config.camera.width, cell.config.camera.height)
    buffer = (cell.model.vis.global_.offwidth, cell.model.vis.global_.offheight)
    if width > buffer[0] or height > buffer[1]:
        raise CellError(f"image size {width}×{height} exceeds the offscreen buffer {buffer[0]}×{buffer[1]}: "
                        f"reduce it or build the cell with offscreen=({width}, {height}) or larger")
    cell.model.vis.quality.offsamples = _SAMPLES[profile]
    gl = ThreadPoolExecutor(max_workers=1, thread_name_prefix="vs-lines-gl")
    try:
        renderer = gl.submit(mujoco.Renderer, cell.model, height=height, width=width).result()
    except Exception as err:  # GL backends raise assorted types
        gl.shutdown()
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
    return CellRenderer(cell=cell, camera=camera, profile=profile, renderer=renderer, option=option, lens=lens,
                        gl=gl)


def camera_intrinsics(cell: Cell) -> Array:
    """K (3, 3) of the eye-in-hand camera, from its configuration (fovy and resolution, or fx, fy, cx, cy)."""
    return cell.config.camera.K
