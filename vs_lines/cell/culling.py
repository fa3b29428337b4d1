"""Leave out of a camera's scene the geoms it cannot see: those whose bounding sphere lies wholly outside its
view frustum (the shop's hall, lamps, clutter, the torch behind the lens).

Mesa's llvmpipe transforms and lights every vertex of every geom it is given before it clips, and MuJoCo
tessellates each cylinder, capsule and box into hundreds of triangles, so a geom out of view still costs its
vertices. Culling it changes no pixel where nothing outside the frustum reaches the image: no shadows (a geom
out of view may cast one into it: the ``quality`` profile keeps every geom) and no reflective material (a
mirror shows what is behind the camera). :func:`visible_geoms` is that test; the renderer hides the others by
moving them, for the one scene update, to a geom group its option does not draw.

Frames: world coordinates (MuJoCo's), the frustum as the scene's camera gives it (OpenGL: x right, y up, the
view along ``forward``), its planes at ``frustum_near``.
"""

from __future__ import annotations

import mujoco
import numpy as np

from vs_lines.geometry.vectors import Array

#: The geom group culled geoms are moved to for a scene update: the option leaves it undrawn.
HIDDEN_GROUP = 5
#: [px] the frustum is widened by this many pixels on each side before the test (the progressive profile's
#: sub-pixel sample offsets move it by up to half a pixel).
MARGIN_PX = 2.0


def cullable(model: mujoco.MjModel, shadows: bool) -> bool:
    """Whether culling leaves the image unchanged: no shadows drawn and no reflective material."""
    return not shadows and not bool(np.any(model.mat_reflectance > 0.0))


def drawn_camera(scene: mujoco.MjvScene) -> mujoco.MjvGLCamera:
    """The camera a mono render draws with: the average of the scene's two eyes (MuJoCo places them ±ipd/2
    along the camera's x axis even without stereo, 3.4 cm apart by default: either eye alone would cull what
    lies near one side of the view)."""
    return mujoco.mjv_averageCamera(scene.camera[0], scene.camera[1])


def visible_geoms(scene_camera: mujoco.MjvGLCamera, width: int, height: int, centres: Array, radii: Array) -> Array:
    """(N,) bool: the spheres (``centres`` (N, 3) [m], ``radii`` (N,) [m], world) that reach into the
    frustum of ``scene_camera`` (a ``width`` × ``height`` image [px], widened by :data:`MARGIN_PX`)."""
    forward = np.asarray(scene_camera.forward, dtype=float)
    up = np.asarray(scene_camera.up, dtype=float)
    right = np.cross(forward, up)
    near, far = float(scene_camera.frustum_near), float(scene_camera.frustum_far)
    bottom, top = float(scene_camera.frustum_bottom), float(scene_camera.frustum_top)
    pixel = (top - bottom) / height
    half_width = scene_camera.frustum_width if scene_camera.frustum_width > 0 else 0.5 * pixel * width
    centre = float(scene_camera.frustum_center)
    left_x, right_x = centre - half_width - MARGIN_PX * pixel, centre + half_width + MARGIN_PX * pixel
    bottom, top = bottom - MARGIN_PX * pixel, top + MARGIN_PX * pixel
    d = np.asarray(centres, dtype=float) - np.asarray(scene_camera.pos, dtype=float)
    x, y, z = d @ right, d @ up, d @ forward
    # each side plane through the eye: inside where a · (x or y) − b · z ≤ 0, outward normal (a, −b) normalised
    inside = (z + radii >= near) & (z - radii <= far)
    for coordinate, slope, sign in ((x, right_x / near, 1.0), (x, left_x / near, -1.0),
                                    (y, top / near, 1.0), (y, bottom / near, -1.0)):
        distance = sign * (coordinate - slope * z) / np.hypot(1.0, slope)
        inside &= distance <= radii
    return inside
