"""Procedural textures of the shop-floor scene (numpy images, no downloads), and their registration in an
``MjSpec`` as 2D textures with a material each.

Every image is deterministic given its generator (seeded from ``[scene] seed``). Images are (N, N, 3) uint8,
RGB. The plates' textures keep each plate's mean colour: only the brightness varies around it, smoothly (a
few centimetres and up), so that the plates' shades still tell the edges apart
(:mod:`vs_lines.vision.identity`) and the seams stay the strongest edges in view.
"""

from __future__ import annotations

import mujoco
import numpy as np

from vs_lines.geometry.vectors import Array

#: Side of a plate's texture [texels]: 0.8 mm per texel on a 0.4 m plate, finer than a pixel at 0.35 m.
PLATE_TEXELS = 512
#: Relative sizes of the mottling's octaves (a fraction of the texture side) and their weights.
_OCTAVES = ((1 / 3, 1.0), (1 / 8, 0.6), (1 / 24, 0.3))


def smooth_field(rng: np.random.Generator, size: int, cell: float) -> Array:
    """(size, size) zero-mean, unit-std noise smooth over ``cell`` (a fraction of the side): a coarse
    Gaussian grid bilinearly interpolated."""
    knots = max(2, round(1 / cell) + 1)
    grid = rng.normal(size=(knots, knots))
    t = np.linspace(0.0, knots - 1.0, size)
    i = np.minimum(t.astype(int), knots - 2)
    f = t - i
    rows = grid[i] * (1 - f)[:, None] + grid[i + 1] * f[:, None]  # (size, knots)
    field = rows[:, i] * (1 - f) + rows[:, i + 1] * f  # (size, size)
    return (field - field.mean()) / max(float(field.std()), 1e-12)


def mottle(rng: np.random.Generator, size: int) -> Array:
    """(size, size) unit-std multi-scale mottling, the look of mill scale or of sprayed primer."""
    field = np.asarray(sum(weight * smooth_field(rng, size, cell) for cell, weight in _OCTAVES))
    return field / float(np.std(field))


def plate_texture(rgb: Array, contrast: float, rng: np.random.Generator, size: int = PLATE_TEXELS) -> np.ndarray:
    """A plate of mean colour ``rgb`` (3,) [0, 1] mottled by ``contrast`` (relative brightness std), with a
    faint warm tint where the mottling is dark (rust under the scale, kept far from the laser's red)."""
    field = mottle(rng, size)
    brightness = 1.0 + contrast * field
    rust = np.clip(-field, 0.0, None)[..., None] * contrast * np.array([0.25, 0.05, -0.2])
    image = np.asarray(rgb)[None, None, :] * brightness[..., None] + rust * np.asarray(rgb).mean()
    return np.clip(np.rint(255 * image), 0, 255).astype(np.uint8)


def platen_texture(size: int = 128, hole_fraction: float = 0.28) -> np.ndarray:
    """One tile of a fixture table's top: ground steel with a dark bore of diameter ``hole_fraction`` of the
    tile in its middle (the table repeats it at the hole pitch)."""
    y, x = np.mgrid[0:size, 0:size] + 0.5
    r = np.hypot(x - size / 2, y - size / 2) / size
    steel = np.array([0.36, 0.37, 0.38]) * (1.0 + 0.04 * np.sin(x * 0.7))[..., None]  # grinding marks
    bore = np.array([0.06, 0.06, 0.07])
    rim = np.clip((r - hole_fraction / 2) / 0.02, 0.0, 1.0)[..., None]  # 0 inside the bore, 1 outside
    return np.clip(np.rint(255 * (bore + rim * (steel - bore))), 0, 255).astype(np.uint8)


def add_textured_material(spec: mujoco.MjSpec, name: str, image: np.ndarray, texrepeat: tuple[float, float] = (1, 1),
                          texuniform: bool = False, specular: float = 0.0, emission: float = 0.0) -> str:
    """Register ``image`` (N, M, 3) uint8 as the 2D texture and material ``name`` of ``spec`` (lit by itself by
    ``emission``); returns ``name``."""
    height, width = image.shape[:2]
    texture = spec.add_texture(name=name, type=mujoco.mjtTexture.mjTEXTURE_2D, width=width, height=height,
                               nchannel=3)
    texture.data = np.ascontiguousarray(image, dtype=np.uint8).tobytes()
    material = spec.add_material(name=name, texrepeat=list(texrepeat), texuniform=texuniform, specular=specular,
                                 shininess=0.0, reflectance=0.0, emission=emission)
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = name
    return name
