"""Recorded images decoded to what the vision reads, RGB (H, W, 3) uint8: encoded files and buffers (OpenCV),
and ROS 2 ``sensor_msgs`` Image / CompressedImage messages (the replay plant's sources)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np


def to_rgb(image: np.ndarray) -> np.ndarray:
    """An 8-bit grey, BGR(A) → RGB (H, W, 3) uint8 image as OpenCV reads it (16-bit scaled down)."""
    if image.dtype == np.uint16:
        image = (image >> 8).astype(np.uint8)
    if image.ndim == 2:
        return cv2.cvtColor(image, cv2.COLOR_GRAY2RGB)
    if image.shape[2] == 4:
        return cv2.cvtColor(image, cv2.COLOR_BGRA2RGB)
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def decode(data: bytes | np.ndarray) -> np.ndarray | None:
    """An encoded image (PNG, JPEG, ...) → RGB, or None when OpenCV cannot decode it."""
    buffer = np.frombuffer(bytes(data), np.uint8) if not isinstance(data, np.ndarray) else data.astype(np.uint8)
    if buffer.size == 0:
        return None
    image = cv2.imdecode(buffer, cv2.IMREAD_UNCHANGED)
    return None if image is None else to_rgb(image)


def read_image(path: Path) -> np.ndarray | None:
    """An image file → RGB, or None when it cannot be read or decoded."""
    try:
        return decode(path.read_bytes())
    except OSError:
        return None


#: sensor_msgs/Image encodings the replay decodes: channels and the OpenCV conversion to RGB (None: as is).
_ENCODINGS: dict[str, tuple[int, int | None]] = {
    "rgb8": (3, None), "bgr8": (3, cv2.COLOR_BGR2RGB), "rgba8": (4, cv2.COLOR_RGBA2RGB),
    "bgra8": (4, cv2.COLOR_BGRA2RGB), "mono8": (1, cv2.COLOR_GRAY2RGB), "8UC1": (1, cv2.COLOR_GRAY2RGB),
    "8UC3": (3, cv2.COLOR_BGR2RGB),
}


def bag_image(message: Any, msgtype: str) -> tuple[np.ndarray | None, str]:
    """A sensor_msgs Image or CompressedImage → (RGB, "") or (None, why not)."""
    if msgtype.endswith("CompressedImage"):
        image = decode(np.asarray(message.data))
        return image, "" if image is not None else f"a {message.format} image that cannot be decoded"
    encoding = str(message.encoding)
    if encoding not in _ENCODINGS:
        return None, f"encoding {encoding!r} is not one the replay reads ({', '.join(_ENCODINGS)})"
    channels, conversion = _ENCODINGS[encoding]
    height, width, step = int(message.height), int(message.width), int(message.step)
    data = np.asarray(message.data, dtype=np.uint8)
    if step < width * channels or data.size < step * height:
        return None, f"{data.size} bytes for a {width}×{height} {encoding} image of step {step}"
    rows = data[:step * height].reshape(height, step)[:, :width * channels]
    image = rows.reshape(height, width, channels) if channels > 1 else rows.reshape(height, width)
    return (np.ascontiguousarray(image) if conversion is None else cv2.cvtColor(image, conversion)), ""
