"""Moving edges (§4.3): search each predicted line's edge along its normals, locate it to sub-pixel accuracy
and fit the line robustly.

Each line is tracked as a ray from the junction: the oriented pixel line l (direction outward), the junction
j (2,) [px], the visible length [px] and the grey-level step across the line (its sign, the polarity, tells
this edge from its neighbours). The edge position along a normal profile p(t) is the first moment of the step,
e = t₀ − ½ + Σ (1 − q(t)), q = (p − a)/(b − a), a and b the plateaus on either side: exact for any symmetric
blur of a step, and it averages the noise of the whole window.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from vs_lines.geometry.vectors import Array
from vs_lines.vision.config import EdgeConfig
from vs_lines.vision.image import grey_at
from vs_lines.vision.lens import Lens
from vs_lines.vision.lines2d import perpendicular

_WINDOW = 3  # half-width of the sub-pixel window around the strongest gradient [samples]



class Rays(NamedTuple):
    """The tracked edges, as rays from one junction.

    Attributes:
        lines: (n, 3) oriented pixel lines; direction (−b, a) points outward from the junction.
        start: (2,) the junction [px].
        lengths: (n,) visible length of each edge from the junction [px].
        steps: (n,) grey-level step across each line, signed: positive when grey grows along its normal (a, b).
    """

    lines: Array
    start: Array
    lengths: Array
    steps: Array

    def take(self, order: Array | list[int]) -> Rays:
        """The rays reordered (or selected) by ``order``."""
        return Rays(self.lines[order], self.start, self.lengths[order], self.steps[order])


class EdgeFit(NamedTuple):
    """The result of one moving-edges search: the refitted rays (NaN for a lost ray), which were found (n,)
    and their inlier counts (n,)."""

    rays: Rays
    found: Array
    inliers: Array


@functools.cache
def sample_fractions(count: int) -> Array:
    """``count`` evenly spaced fractions u = 0 … 1 of each searched span (cached: the same every frame)."""
    return np.linspace(0.0, 1.0, count)


@functools.cache
def _offsets(half: int) -> Array:
    """Profile offsets −half … half [px] (cached)."""
    return np.arange(-half, half + 1, dtype=float)


#: (2W+3, 2) weights giving the plateaus (a, b) from the samples around a peak: the mean of the window's first
#: sample and the one before it, and of its last and the one after it.
_PLATEAUS = np.zeros((2 * _WINDOW + 3, 2), dtype=np.float32)
_PLATEAUS[:2, 0] = _PLATEAUS[-2:, 1] = 0.5
_WINDOW_SPAN = np.arange(-_WINDOW - 1, _WINDOW + 2)  # profile indices around a peak, plateau samples included
_WINDOW_ONES = np.ones(2 * _WINDOW + 1, dtype=np.float32)


@functools.cache
def _powers(x_bytes: bytes) -> Array:
    """The columns 1, x, x² (m, 3) of abscissae x (m,) given as float64 bytes (cached: the same every frame)."""
    x = np.frombuffer(x_bytes)
    return np.stack([np.ones_like(x), x, x * x], axis=1)


@functools.cache
def _row_starts(rows: int, length: int) -> Array:
    """Flat index of the first sample of each of ``rows`` profiles of ``length`` samples (cached)."""
    return np.arange(rows) * length


def sample_points(origins: Array, directions: Array, s: Array, shape: tuple[int, int], config: EdgeConfig,
                  avoid: Array | None) -> tuple[Array, Array, Array]:
    """Search points at abscissae s (n, S) [px] along n lines from their origins (n, 2) [px] in their unit
    directions (n, 2): their x and y (n, S) [px] (kept apart: numpy is slow on a trailing axis of 2), and
    which lie inside the image border and away from the point ``avoid`` (2,) (the laser spot) (n, S)."""
    x = origins[:, :1] + s * directions[:, :1]
    y = origins[:, 1:] + s * directions[:, 1:]
    height, width = shape
    margin = config.border_px + config.search_px + _WINDOW + 1
    keep = (x > margin) & (x < width - 1 - margin) & (y > margin) & (y < height - 1 - margin)
    if avoid is not None and math.isfinite(avoid[0]) and math.isfinite(avoid[1]):
        keep &= (x - avoid[0]) ** 2 + (y - avoid[1]) ** 2 > config.spot_skip_px**2
    return x, y, keep


def edge_offsets(profiles: Array, min_step: Array | float) -> tuple[Array, Array, Array]:
    """Sub-pixel positions (m,) [px from the profile centre] of rising grey-level steps in profiles (m, 2R+1)
    sampled every pixel (search a falling step in the reversed profile), at least ``min_step`` (m,) [grey
    levels] high: the offsets, which profiles hold such a step, and the measured steps b − a (m,)."""
    profiles = np.ascontiguousarray(profiles)
    m, length = profiles.shape
    lo, hi = _WINDOW + 1, length - _WINDOW - 2  # profile indices where the full window and plateaus fit
    peak = (profiles[:, lo + 1:hi + 1] - profiles[:, lo - 1:hi - 1]).argmax(axis=1)  # strongest rise, from lo
    around = profiles.take((peak + lo + _row_starts(m, length))[:, None] + _WINDOW_SPAN)  # (m, 2W+3)
    a, b = (around @ _PLATEAUS).T
    step = b - a
    valid = step >= min_step
    q = around[:, 1:-1] - a[:, None]
    q /= np.maximum(step, 1e-3)[:, None]  # only valid steps (≥ min_step > 0) are used
    np.minimum(np.maximum(q, 0.0, out=q), 1.0, out=q)
    edge = (peak + (lo + _WINDOW + 0.5 - (length - 1) // 2)) - q @ _WINDOW_ONES  # (peak − W) − ½ + Σ (1 − q)
    return edge, valid, step


def _lower_median(values: Array, count: Array) -> Array:
    """The lower median along the last axis of ``values`` (..., m) whose first ``count`` (...) entries, once
    sorted, are the valid ones (invalid entries are +inf); NaN where ``count`` is 0."""
    ranked = np.sort(values, axis=-1)
    middle = np.take_along_axis(ranked, np.maximum(count - 1, 0)[..., None] // 2, axis=-1)[..., 0]
    return np.where(count > 0, middle, np.nan)


def repeated_median(x: Array, offsets: Array, valid: Array) -> tuple[Array, Array]:
    """Siegel's repeated-median lines offset = a + b x through the ``valid`` (n, m) points of ``offsets`` (n, m)
    at abscissae x (m,): b = med_i med_j (o_j − o_i) / (x_j − x_i), a = med_i (o_i − b x_i). Half of the
    points may be outliers, on one side and bunched (tack welds along a seam) without moving the line, where a
    least-squares start would be pulled toward them. Returns the intercepts and slopes (n,), NaN where fewer
    than two points are valid."""
    dx = x[None, :] - x[:, None]  # (m, m)
    pairs = valid[:, :, None] & valid[:, None, :] & (dx != 0.0)  # (n, m, m)
    with np.errstate(divide="ignore", invalid="ignore"):
        slopes = np.where(pairs, (offsets[:, None, :] - offsets[:, :, None]) / dx, np.inf)
    per_point = _lower_median(slopes, pairs.sum(axis=2))  # (n, m): each point's median slope
    usable = valid & np.isfinite(per_point)
    slope = _lower_median(np.where(usable, per_point, np.inf), usable.sum(axis=1))
    with np.errstate(invalid="ignore"):
        intercepts = np.where(valid, offsets - slope[:, None] * x, np.inf)
    return _lower_median(intercepts, valid.sum(axis=1)), slope


def robust_fit_offsets(x: Array, offsets: Array, valid: Array, threshold_sigma: float,
                       iterations: int = 3) -> tuple[Array, Array, Array]:
    """Robust straight-line fits offset = a + b x (n) to edge offsets (n, m) [px] measured along the normals of
    n predicted lines at the abscissae x (m,) shared by all lines, where ``valid`` (n, m): the intercepts a
    (n,) [px], slopes b (n,) [px per unit of x] and inlier masks (n, m).

    Starts from the repeated-median line (:func:`repeated_median`), keeps the points whose residual is within
    ``threshold_sigma`` robust standard deviations (1.4826 × the median absolute residual, at least 0.5 px /
    ``threshold_sigma``), then refits by least squares in the offsets (the abscissae are exact: the search
    points are placed) on the inliers, until they settle. NaN where fewer than two inliers."""
    powers = _powers(x.tobytes())  # (m, 3): 1, x, x²
    rows = _row_starts(*offsets.shape)
    intercept, slope = repeated_median(x, offsets, valid)
    inliers = valid
    with np.errstate(divide="ignore", invalid="ignore"):  # fewer than two inliers: NaN
        for _ in range(iterations + 1):
            residual = np.abs(offsets - intercept[:, None] - slope[:, None] * x)
            ranked = np.sort(np.where(inliers, residual, np.inf), axis=1)
            middle = ranked.take(rows + np.maximum(inliers.sum(axis=1) - 1, 0) // 2)
            sigma = np.maximum(1.4826 * middle, 0.5 / threshold_sigma)
            settled = inliers
            inliers = valid & (residual <= threshold_sigma * sigma[:, None])
            weights = inliers.astype(float)
            count, sum_x, sum_xx = (weights @ powers).T  # (n,) each
            sum_o, sum_xo = ((weights * offsets) @ powers[:, :2]).T
            slope = (count * sum_xo - sum_x * sum_o) / (count * sum_xx - sum_x * sum_x)
            intercept = (sum_o - slope * sum_x) / count
            if not (inliers ^ settled).any():
                break
    return intercept, slope, inliers


def track_rays(image: np.ndarray, rays: Rays, config: EdgeConfig, avoid: Array | None = None,
               lens: Lens | None = None) -> EdgeFit:
    """Search the edges of ``rays`` near their predicted positions in ``image`` (H, W, 3) and refit each (rays,
    ``avoid`` and the result in ideal pixels when the image is seen through a ``lens``).

    Each line is searched in its own frame: abscissa s along it from the foot of the junction, offset o along
    its normal n (profiles run the way grey rises across the edge: n times the polarity); the edge points give
    o = α + β s, i.e. the refitted line through foot + α n with direction (d + β n) / √(1 + β²), oriented as
    the predicted one."""
    normal = rays.lines[:, :2]  # (n, 2)
    direction = perpendicular(normal)
    foot = rays.start - (normal @ rays.start + rays.lines[:, 2])[:, None] * normal  # (n, 2) junction on each line
    skip = config.junction_skip_px
    spans = np.maximum(rays.lengths, skip + 1.0) - skip  # (n,) [px] searched beyond the junction's blur
    u = sample_fractions(config.samples)
    s = skip + u * spans[:, None]  # (n, S) [px]
    x, y, keep = sample_points(foot, direction, s, image.shape[:2], config, avoid)
    n, count = keep.shape
    polarity = np.where(rays.steps < 0.0, -1.0, 1.0)  # (n,)
    t = _offsets(config.search_px + _WINDOW + 1)  # (2R+1,) [px]
    rising = polarity[:, None] * normal  # (n, 2) the normal, the way grey rises
    probe_x = x[:, :, None] + t * rising[:, :1, None]  # (n, S, 2R+1) [px]
    probe_y = y[:, :, None] + t * rising[:, 1:, None]
    profiles = grey_at(image, probe_x.reshape(n * count, -1), probe_y.reshape(n * count, -1), lens)  # (nS, 2R+1)
    offsets, valid, measured = edge_offsets(profiles, np.repeat(config.min_contrast * np.abs(rays.steps), count))
    offsets = offsets.reshape(n, count) * polarity[:, None]  # along the normal
    a, b, inliers = robust_fit_offsets(u, offsets, valid.reshape(n, count) & keep, config.outlier_px)
    slope = b / spans  # o = a + b u with s = skip + u span
    intercept = a - slope * skip
    counts = inliers.sum(axis=1)
    found = (counts >= config.min_inliers) & np.isfinite(slope)
    scale = 1.0 / np.sqrt(1.0 + slope * slope)
    # the refitted line: normal (n − β d) scale through foot + α n, i.e. scale (l − β (d, −dᵀj) − α (0, 0, 1))
    across = np.column_stack([direction, -(direction @ rays.start)])  # (n, 3) the normal line at the junction
    lines = (rays.lines - slope[:, None] * across) * scale[:, None]
    lines[:, 2] -= intercept * scale
    lengths = (np.where(inliers, s + slope[:, None] * offsets, -np.inf).max(axis=1)) * scale  # along the new line
    steps = polarity * (inliers * measured.reshape(n, count)).sum(1) / np.maximum(counts, 1)
    if not found.all():  # a lost ray has no line: NaN, never a stale or meaningless one
        lines[~found], lengths[~found], steps[~found] = np.nan, np.nan, np.nan
    fitted = Rays(lines, rays.start, lengths, steps)
    return EdgeFit(fitted, found, counts)


def visible_lengths(start: Array, directions: Array, shape: tuple[int, int]) -> Array:
    """Distances (n,) [px] from ``start`` (2,) inside the image along unit ``directions`` (n, 2) to the image
    border (0 when ``start`` is outside).

    Along d the border x ∈ [0, W − 1] is left at t = max((W − 1 − x) / d_x, −x / d_x) (the positive root for
    either sign of d_x), likewise in y; the nearer of the two."""
    height, width = shape
    x, y = start.tolist()
    if not (0.0 <= x <= width - 1.0 and 0.0 <= y <= height - 1.0):
        return np.zeros(len(directions))
    with np.errstate(divide="ignore", invalid="ignore"):
        ahead = np.maximum((np.array([width - 1.0, height - 1.0]) - start) / directions, -start / directions)
    return np.where(directions == 0.0, np.inf, ahead).min(axis=1)  # an axis-parallel ray never meets that border


def rays_between(image: np.ndarray, start: Array, ends: Array, probe_px: float = 5.0,
                 lens: Lens | None = None) -> Rays:
    """The rays from ``start`` (2,) to ``ends`` (n, 2) [px], cut at the image border, with the grey step
    across each measured in ``image`` (median over points along it of the grey difference ``probe_px`` either
    side; points in ideal pixels when the image is seen through a ``lens``)."""
    start = np.asarray(start, dtype=float)
    direction = (ends - start) / np.linalg.norm(ends - start, axis=1)[:, None]  # (n, 2)
    normal = -perpendicular(direction)  # (d_y, −d_x): the line's (a, b), so that (−b, a) = d
    lines = np.column_stack([normal, -(normal @ start)])
    lengths = np.minimum(np.linalg.norm(ends - start, axis=1), visible_lengths(start, direction, image.shape[:2]))
    along = start + (np.linspace(0.2, 0.9, 16)[None, :, None] * lengths[:, None, None]) * direction[:, None, :]
    across = probe_px * normal[:, None, :]
    plus, minus = along + across, along - across  # (n, 16, 2)
    grey_plus = grey_at(image, plus[..., 0], plus[..., 1], lens)
    steps = np.median(grey_plus - grey_at(image, minus[..., 0], minus[..., 1], lens), axis=1)
    return Rays(lines, start, lengths, steps)
