"""Image access: validation, grey levels at sub-pixel points, and whole-image sanity checks.

Pixel (x, y) has its centre at integer coordinates (x right, y down), as in :mod:`vs_lines.geometry.camera`.
Grey = 0.299 R + 0.587 G + 0.114 B [grey levels].
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from vs_lines.geometry.vectors import Array
from vs_lines.io import write_bytes
from vs_lines.vision.config import ImageCheckConfig, VisionError
from vs_lines.vision.lens import Lens

_GREY = np.array([0.299, 0.587, 0.114], dtype=np.float32)


def check_image(image: object) -> np.ndarray:
    """``image`` as a (H, W, 3) uint8 array, or VisionError naming the expected shape and type."""
    array = np.asarray(image)
    if array.ndim != 3 or array.shape[2] != 3 or array.dtype != np.uint8 or min(array.shape[:2]) < 16:
        raise VisionError(f"expected an RGB image of shape (H, W, 3), dtype uint8, H, W ≥ 16; got shape "
                          f"{array.shape} and dtype {array.dtype}")
    return array


def encode_jpeg(image: np.ndarray, quality: int = 80) -> bytes | None:
    """The RGB ``image`` (H, W, 3) uint8 as JPEG bytes at ``quality`` (0–100), or None if encoding fails."""
    ok, encoded = cv2.imencode(".jpg", np.ascontiguousarray(image[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, quality])
    return encoded.tobytes() if ok else None


def write_png(path: str | os.PathLike[str], image: np.ndarray) -> bool:
    """Write the RGB ``image`` (H, W, 3) uint8 to ``path`` as PNG, atomically (:func:`vs_lines.io.write_bytes`);
    False if it could not be encoded.

    Raises:
        OutputError: the write failed (exit 74), naming the file.
    """
    ok, encoded = cv2.imencode(".png", np.ascontiguousarray(image[..., ::-1]))
    if ok:
        write_bytes(Path(os.fspath(path)), encoded.tobytes())
    return bool(ok)


def grey_at(image: np.ndarray, x: Array, y: Array, lens: Lens | None = None) -> Array:
    """Bilinear grey levels (m, k) at sub-pixel points x, y (m, k) [px] (OpenCV remap: positions on a 1/32 px
    grid, border pixels replicated); with a ``lens``, x and y are ideal pixels, sampled where the lens images
    them."""
    if lens is not None:
        x, y = lens.to_image(x, y)
    map_x, map_y = np.asarray(x, dtype=np.float32), np.asarray(y, dtype=np.float32)
    rgb = cv2.remap(image, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return rgb.astype(np.float32) @ _GREY


def image_problem(image: np.ndarray, config: ImageCheckConfig) -> str | None:
    """Why nothing can be seen in ``image`` ('black image', 'saturated image', 'no contrast'), or None.

    The 1st and 99th grey percentiles are taken on a sparse grid (every 8th pixel) to stay cheap.
    """
    grey = (image[::8, ::8] @ _GREY).ravel()
    k_low, k_high = len(grey) // 100, len(grey) - 1 - len(grey) // 100
    low, high = np.partition(grey, [k_low, k_high])[[k_low, k_high]]
    if high < config.black_level:
        return "black image"
    if low > config.saturated_level:
        return "saturated image"
    if high - low < config.min_spread:
        return "no contrast in the image"
    return None
