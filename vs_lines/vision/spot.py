"""The laser spot: a small red blob. Its position is the redness-weighted centroid of the red pixels.

Redness r = R − max(G, B) [grey levels]; the spot is the pixels with r above ``min_redness`` and those within
3 px of them (the rim, where a beam's profile fades out), each weighing its redness above the background's
(the median of the window's top row) by more than 3 robust standard deviations of that row's noise: a weight
that goes to 0 continuously where the profile meets the background, so the centroid moves with the spot,
without jumps as pixels enter or leave the mask. Tracking looks in a
window around the predicted spot, detection in the whole image (on a coarse grid first, then in a window).
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import cv2
import numpy as np

from vs_lines.geometry.vectors import Array
from vs_lines.vision.config import EdgeConfig, SpotConfig

_COARSE = 2  # detection searches every 2nd pixel of every 2nd row first
#: The rim: pixels within RIM_PX of the spot's core, where a beam's profile fades into the background.
RIM_PX = 3
_RIM = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * RIM_PX + 1, 2 * RIM_PX + 1))


class Spot(NamedTuple):
    """A located spot: ``pixel`` (2,) [px] (NaN when not found), ``area`` its pixel count."""

    pixel: Array
    area: int


NO_SPOT = Spot(np.full(2, np.nan), 0)


def redness(image: np.ndarray) -> Array:
    """R − max(G, B) (..., H, W) as int16 [grey levels]."""
    rgb = image.astype(np.int16)
    return rgb[..., 0] - np.maximum(rgb[..., 1], rgb[..., 2])


def skip_radius(spot: Spot, least_px: float, search_px: float) -> float:
    """How far from the spot's centre the edge search's sample points keep off [px]: ``least_px`` while the
    spot (its core's radius √(area/π) and its :data:`RIM_PX` rim) fits inside it; a larger spot (seen up close)
    by its rim plus the ``search_px`` each search profile reaches from its sample point."""
    rim = math.sqrt(spot.area / math.pi) + RIM_PX
    return least_px if rim <= least_px else rim + search_px


def edges_off_spot(edges: EdgeConfig, spot: Spot) -> EdgeConfig:
    """``edges`` with its ``spot_skip_px`` widened to :func:`skip_radius` of ``spot`` (itself when unchanged)."""
    skip = skip_radius(spot, edges.spot_skip_px, edges.search_px)
    return edges if skip == edges.spot_skip_px else dataclasses.replace(edges, spot_skip_px=skip)


def _background(row: Array) -> tuple[float, float]:
    """Median and robust spread (1.4826 × median absolute deviation) of the redness of ``row`` (off the spot)."""
    median = float(np.median(row))
    return median, 1.4826 * float(np.median(np.abs(row - median)))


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
    background, spread = _background(r[0])  # the window's top row is off the spot
    weight = np.maximum(r - (background + 3.0 * spread), 0) * cv2.dilate(core.view(np.uint8), _RIM)  # int16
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
