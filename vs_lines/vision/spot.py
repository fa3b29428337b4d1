"""The laser spot: a small red blob. Its position is the redness-weighted centroid of the red pixels.

Redness r = R − max(G, B) [grey levels]; the spot is the pixels with r above ``min_redness`` and their
neighbours (the anti-aliased rim), each weighing r − r_background, which is proportional to the spot's coverage
of the pixel: the centroid of coverage is the sub-pixel centre of the spot's image. Tracking looks in a
window around the predicted spot, detection in the whole image (on a coarse grid first, then in a window).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import cv2
import numpy as np

from vs_lines.geometry.vectors import Array
from vs_lines.vision.config import SpotConfig

_COARSE = 2  # detection searches every 2nd pixel of every 2nd row first
_RIM = np.ones((3, 3), np.uint8)  # the rim: pixels next to the spot's core


class Spot(NamedTuple):
    """A located spot: ``pixel`` (2,) [px] (NaN when not found), ``area`` its pixel count."""

    pixel: Array
    area: int


NO_SPOT = Spot(np.full(2, np.nan), 0)


def redness(image: np.ndarray) -> Array:
    """R − max(G, B) (..., H, W) as int16 [grey levels]."""
    rgb = image.astype(np.int16)
    return rgb[..., 0] - np.maximum(rgb[..., 1], rgb[..., 2])


def spot_in_window(image: np.ndarray, centre: Array, config: SpotConfig) -> Spot:
    """The spot in the window of half-size ``config.window_px`` around ``centre`` (2,) [px], or NO_SPOT."""
    if not (math.isfinite(centre[0]) and math.isfinite(centre[1])):
        return NO_SPOT
    height, width = image.shape[:2]
    cx, cy, half = round(float(centre[0])), round(float(centre[1])), config.window_px
    x0, y0 = min(max(cx - half, 0), width - 1), min(max(cy - half, 0), height - 1)
    x1, y1 = min(max(cx + half + 1, 1), width), min(max(cy + half + 1, 1), height)
    r = redness(image[y0:y1, x0:x1])  # int16
    core = r > config.min_redness
    count = int(np.count_nonzero(core))
    if not config.min_pixels <= count <= config.max_pixels:
        return NO_SPOT
    top = sorted(r[0].tolist())  # the window's top row, off the spot: its median is the background
    weight = np.maximum(r - top[len(top) // 2], 0) * cv2.dilate(core.view(np.uint8), _RIM)  # int16
    m = cv2.moments(weight.astype(np.float32))
    if m["m00"] <= 0.0:
        return NO_SPOT
    return Spot(np.array([x0 + m["m10"] / m["m00"], y0 + m["m01"] / m["m00"]]), count)


def detect_spot(image: np.ndarray, config: SpotConfig) -> Spot:
    """The reddest blob of the whole image, refined in a window, or NO_SPOT."""
    sparse = image[::_COARSE, ::_COARSE]
    coarse = cv2.subtract(np.ascontiguousarray(sparse[..., 0]),  # saturating uint8 R − max(G, B)
                          cv2.max(np.ascontiguousarray(sparse[..., 1]), np.ascontiguousarray(sparse[..., 2])))
    _, peak, _, (column, row) = cv2.minMaxLoc(coarse)
    if peak <= config.min_redness:
        return NO_SPOT
    spot = spot_in_window(image, np.array([column, row], dtype=float) * _COARSE, config)
    if np.all(np.isfinite(spot.pixel)):  # recentre once: the first window may cut the blob
        spot = spot_in_window(image, spot.pixel, config)
    return spot


def track_spot(image: np.ndarray, predicted: Array, config: SpotConfig) -> Spot:
    """The spot near ``predicted`` (2,) [px]; falls back to :func:`detect_spot` when it is not there."""
    spot = spot_in_window(image, predicted, config)
    x, y = spot.pixel.tolist()
    if math.isfinite(x) and math.isfinite(y):
        reach = config.window_px - 3
        touches = abs(x - round(float(predicted[0]))) > reach or abs(y - round(float(predicted[1]))) > reach
        return spot_in_window(image, spot.pixel, config) if touches else spot
    return detect_spot(image, config)
