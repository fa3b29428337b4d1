"""The laser spot: a small red blob. Its position is the redness-weighted centroid of the red pixels.

Redness r = R − max(G, B) [grey levels]; the spot is the pixels with r above ``min_redness`` and those within
3 px of them (the rim, where a beam's profile fades out), each weighing its redness above the background's
(the median of the window's top row) by more than 3 robust standard deviations of that row's noise: a weight
that goes to 0 continuously where the profile meets the background, so the centroid moves with the spot,
without jumps as pixels enter or leave the mask. Tracking looks in a
window around the predicted spot, detection in the whole image (on a coarse grid first, then in a window).

Once the laser's image line is learned (§4.2, Remark 3), the spot of the rigidly linked laser can only be on it:
detection searches only the band of pixels within ``BAND_PX`` of that line (a red thing elsewhere is never the
spot). Where no pixel of the band is redder than ``min_redness`` (a far spot, dimmed and spread by blur, JPEG
and exposure: under the ``harsh`` camera in the shop, `complex`'s spot peaks at 83 at the taught pose, 46 at the
start and 31–51 backed off 0.1–0.35 m, while the band's next-reddest place reaches 4–11 and the shop's red
things off the band 15–35: ``scripts/laser_spot_redness.py``), the
band is searched for a dim spot: the redness smoothed over the spot's scale less its local background (the
mean over ``_BACKGROUND_PX``), whose peak must stand ``RUNNER_UP_FACTOR`` times above the band's next-reddest
place ``_APART_PX`` away (the band's own distractors and noise measure what a spot must beat); its core is
then the pixels above half its contrast over the local background, and tracking keeps that threshold until
the spot is bright again (then the core is the taught spot's, the pixels above ``min_redness``: the spot near
the goal is located as it was taught).
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import cv2
import numpy as np

from vs_lines.geometry import LaserLine
from vs_lines.geometry.vectors import Array
from vs_lines.vision.config import EdgeConfig, SpotConfig
from vs_lines.vision.lens import Lens

_COARSE = 2  # detection searches every 2nd pixel of every 2nd row first
#: Half-width of the band around the learned laser line that detection searches [px].
BAND_PX = 10
#: A dim spot's contrast over its background stands this many times above the band's next-reddest place.
RUNNER_UP_FACTOR = 2.0
_SPOT_SCALE_PX = 1.0  # σ of the smoothing that matches a far spot [px]
_BACKGROUND_PX = 21  # side of the box whose mean is the local background [px]
_APART_PX = 12  # the runner-up is at least this far from the peak [px]
#: The rim: pixels within RIM_PX of the spot's core, where a beam's profile fades into the background.
RIM_PX = 3
_RIM = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * RIM_PX + 1, 2 * RIM_PX + 1))


class Spot(NamedTuple):
    """A located spot: ``pixel`` (2,) [px] (NaN when not found), ``area`` its pixel count and the redness
    ``threshold`` its core was found with [grey levels] (NaN when not found)."""

    pixel: Array
    area: int
    threshold: float = math.nan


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


def spot_in_window(image: np.ndarray, centre: Array, config: SpotConfig, threshold: float | None = None) -> Spot:
    """The spot in the window of half-size ``config.window_px`` around ``centre`` (2,) [px], its core the
    pixels redder than ``threshold`` (a dim spot's), or than ``config.min_redness`` where the window holds
    any (by default, and always once the spot is bright again: the centroid near the goal is the taught
    one's, whose core was the same), or NO_SPOT."""
    if not (math.isfinite(centre[0]) and math.isfinite(centre[1])):
        return NO_SPOT
    height, width = image.shape[:2]
    cx, cy, half = round(float(centre[0])), round(float(centre[1])), config.window_px
    x0, y0 = min(max(cx - half, 0), width - 1), min(max(cy - half, 0), height - 1)
    x1, y1 = min(max(cx + half + 1, 1), width), min(max(cy + half + 1, 1), height)
    r = redness(image[y0:y1, x0:x1])  # int16
    if threshold is None or threshold >= config.min_redness or r.max() > config.min_redness:
        threshold = config.min_redness
    core = r > threshold
    count = int(np.count_nonzero(core))
    if not config.min_pixels <= count <= config.max_pixels:
        return NO_SPOT
    background, spread = _background(r[0])  # the window's top row is off the spot
    weight = np.maximum(r - (background + 3.0 * spread), 0) * cv2.dilate(core.view(np.uint8), _RIM)  # int16
    m = cv2.moments(weight.astype(np.float32))
    if m["m00"] <= 0.0:
        return NO_SPOT
    return Spot(np.array([x0 + m["m10"] / m["m00"], y0 + m["m01"] / m["m00"]]), count, threshold)


def laser_band(shape: tuple[int, int], laser_line: LaserLine, lens: Lens | None = None,
               half_width_px: float = BAND_PX) -> np.ndarray:
    """The band (H, W) uint8 (1 inside) of the image pixels within ``half_width_px`` of the learned laser line
    (in ideal pixels; drawn through its points' image pixels when seen through a ``lens``, where it bends)."""
    height, width = shape
    reach = math.hypot(width, height)
    s = np.arange(-reach, reach + 4.0, 4.0) + laser_line.coordinate(np.array([width, height]) / 2.0)
    points = laser_line.origin + s[:, None] * laser_line.direction  # (m, 2) ideal pixels
    inside = ((points > -half_width_px) & (points < np.array([width, height]) + half_width_px)).all(axis=1)
    points = points[inside]
    if lens is not None:
        points = np.stack(lens.to_image(points[:, 0], points[:, 1]), axis=-1)
    band = np.zeros(shape, np.uint8)
    if len(points) >= 2:
        cv2.polylines(band, [np.round(points * 16).astype(np.int32)], False, 1, 2 * round(half_width_px) + 1,
                      cv2.LINE_8, 4)
    return band


def dim_spot(image: np.ndarray, band: np.ndarray) -> tuple[Array, float] | None:
    """The dimmest spot the ``band`` (H, W) uint8 can tell from its own distractors and noise: the peak (2,)
    [px] of the smoothed redness less its local background and the raw redness threshold of its core (the
    local background plus half the peak's contrast), or None where the peak does not stand
    :data:`RUNNER_UP_FACTOR` times above the band's next-reddest place."""
    r = redness(image).astype(np.float32)
    background = cv2.blur(r, (_BACKGROUND_PX, _BACKGROUND_PX))
    contrast = cv2.GaussianBlur(r, (0, 0), _SPOT_SCALE_PX) - background
    inside = band > 0
    _, peak, _, (column, row) = cv2.minMaxLoc(contrast, band)
    apart = inside.copy()
    cv2.circle(apart.view(np.uint8), (column, row), _APART_PX, 0, -1)
    runner_up = float(contrast[apart].max()) if apart.any() else 0.0
    if peak <= RUNNER_UP_FACTOR * max(runner_up, 1.0):
        return None
    return np.array([column, row], dtype=float), float(background[row, column] + peak / 2.0)


def detect_spot(image: np.ndarray, config: SpotConfig, band: np.ndarray | None = None) -> Spot:
    """The reddest blob of the whole image (of the ``band`` (H, W) uint8 of :func:`laser_band` where given,
    and there a :func:`dim_spot` where none is redder than ``min_redness``), refined in a window, or
    NO_SPOT."""
    sparse = image[::_COARSE, ::_COARSE]
    coarse = cv2.subtract(np.ascontiguousarray(sparse[..., 0]),  # saturating uint8 R − max(G, B)
                          cv2.max(np.ascontiguousarray(sparse[..., 1]), np.ascontiguousarray(sparse[..., 2])))
    mask = None if band is None else np.ascontiguousarray(band[::_COARSE, ::_COARSE])
    if mask is not None and not mask.any():
        return NO_SPOT
    _, peak, _, (column, row) = cv2.minMaxLoc(coarse, mask)
    centre, threshold = np.array([column, row], dtype=float) * _COARSE, config.min_redness
    if peak <= threshold:
        dim = dim_spot(image, band) if band is not None else None
        if dim is None:
            return NO_SPOT
        centre, threshold = dim[0], min(dim[1], config.min_redness)
    spot = spot_in_window(image, centre, config, threshold)
    if np.all(np.isfinite(spot.pixel)):  # recentre once: the first window may cut the blob
        spot = spot_in_window(image, spot.pixel, config, threshold)
    return spot


def track_spot(image: np.ndarray, predicted: Array, config: SpotConfig, threshold: float | None = None,
               band: np.ndarray | None = None) -> Spot:
    """The spot near ``predicted`` (2,) [px], its core redder than ``threshold`` (default ``min_redness``);
    falls back to :func:`detect_spot` (in the ``band`` where given) when it is not there."""
    spot = spot_in_window(image, predicted, config, threshold)
    x, y = spot.pixel.tolist()
    if math.isfinite(x) and math.isfinite(y):
        reach = config.window_px - 3
        touches = abs(x - round(float(predicted[0]))) > reach or abs(y - round(float(predicted[1]))) > reach
        return spot_in_window(image, spot.pixel, config, threshold) if touches else spot
    return detect_spot(image, config, band)
