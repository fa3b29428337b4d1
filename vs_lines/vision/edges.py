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
from vs_lines.vision.lines2d import directions_of, perpendicular, robust_fit_lines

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
    """The result of one moving-edges search: the refitted rays (a lost ray keeps its predicted line), which
    were found (n,) and their inlier counts (n,)."""

    rays: Rays
    found: Array
    inliers: Array


@functools.cache
def _unit_steps(count: int) -> Array:
    """``count`` evenly spaced fractions 0 … 1 (cached: the same every frame)."""
    return np.linspace(0.0, 1.0, count)


@functools.cache
def _offsets(half: int) -> Array:
    """Profile offsets −half … half [px] (cached)."""
    return np.arange(-half, half + 1, dtype=float)


def sample_points(rays: Rays, shape: tuple[int, int], config: EdgeConfig, avoid: Array | None) -> tuple[Array, Array]:
    """Search points (n, S, 2) [px] on the predicted rays, from the junction skip to the predicted length,
    and which lie inside the image border and away from the point ``avoid`` (2,) (the laser spot) (n, S)."""
    lines, skip = rays.lines, config.junction_skip_px
    lengths = np.maximum(rays.lengths, skip + 1.0)
    s = skip + _unit_steps(config.samples) * (lengths[:, None] - skip)  # (n, S)
    points = rays.start + s[..., None] * directions_of(lines)[:, None, :]  # (n, S, 2)
    points -= (points @ lines[:, :2, None] + lines[:, None, 2:3]) * lines[:, None, :2]  # onto the lines
    height, width = shape
    margin = config.border_px + config.search_px + _WINDOW + 1
    x, y = points[..., 0], points[..., 1]
    keep = (x > margin) & (x < width - 1 - margin) & (y > margin) & (y < height - 1 - margin)
    if avoid is not None and math.isfinite(avoid[0]) and math.isfinite(avoid[1]):
        keep &= (x - avoid[0]) ** 2 + (y - avoid[1]) ** 2 > config.spot_skip_px**2
    return points, keep


def edge_offsets(profiles: Array, polarity: Array, min_step: Array) -> tuple[Array, Array, Array]:
    """Sub-pixel edge offsets (m,) [px from the profile centre] in grey profiles (m, 2R+1) sampled every pixel,
    for steps of sign ``polarity`` (m,) and size at least ``min_step`` (m,) [grey levels]: the offsets, which
    profiles hold such an edge, and the measured steps b − a (m,)."""
    m, length = profiles.shape
    half = (length - 1) // 2
    gradient = polarity[:, None] * (profiles[:, 2:] - profiles[:, :-2])  # (m, 2R−1), centred at index 1 … 2R−1
    lo, hi = _WINDOW + 1, length - _WINDOW - 2  # profile indices where the full window and plateaus fit
    peak = np.argmax(gradient[:, lo - 1:hi], axis=1) + lo  # profile index of the strongest matching gradient
    rows = np.arange(m)
    window = profiles[rows[:, None], peak[:, None] + np.arange(-_WINDOW, _WINDOW + 1)]  # (m, 2W+1)
    a = 0.5 * (window[:, 0] + profiles[rows, peak - _WINDOW - 1])
    b = 0.5 * (window[:, -1] + profiles[rows, peak + _WINDOW + 1])
    step = b - a
    valid = polarity * step >= min_step  # so that step ≠ 0 wherever the offset is used
    q = np.clip((window - a[:, None]) / np.where(step == 0.0, 1.0, step)[:, None], 0.0, 1.0)
    edge = (peak - _WINDOW) - 0.5 + (1.0 - q).sum(axis=1)
    return edge - half, valid, step


def track_rays(image: np.ndarray, rays: Rays, config: EdgeConfig, avoid: Array | None = None) -> EdgeFit:
    """Search the edges of ``rays`` near their predicted positions in ``image`` (H, W, 3) and refit each."""
    base, keep = sample_points(rays, image.shape[:2], config, avoid)  # (n, S, 2), (n, S)
    n, count = keep.shape
    normal = rays.lines[:, :2]  # (n, 2)
    t = _offsets(config.search_px + _WINDOW + 1)  # (2R+1,)
    probe = base[:, :, None, :] + t[:, None] * normal[:, None, None, :]  # (n, S, 2R+1, 2)
    profiles = grey_at(image, probe.reshape(n * count, -1, 2))  # (n S, 2R+1)
    step = np.repeat(rays.steps, count)
    offsets, valid, measured = edge_offsets(profiles, np.sign(step), config.min_contrast * np.abs(step))
    points = base + offsets.reshape(n, count, 1) * normal[:, None, :]
    valid = valid.reshape(n, count) & keep & np.isfinite(offsets).reshape(n, count)
    points[~valid] = 0.0
    lines, inliers = robust_fit_lines(points, valid, config.outlier_px)
    lines[(lines[:, :2] * normal).sum(1) < 0] *= -1.0  # keep each line's orientation
    along = ((points - rays.start) * directions_of(lines)[:, None, :]).sum(-1)  # (n, S) [px]
    counts = inliers.sum(axis=1)
    found = counts >= config.min_inliers
    lengths = np.where(inliers, along, -np.inf).max(axis=1)
    steps = np.where(inliers, measured.reshape(n, count), 0.0).sum(1) / np.maximum(counts, 1)
    fitted = Rays(np.where(found[:, None], lines, rays.lines), rays.start, np.where(found, lengths, rays.lengths),
                  np.where(found, steps, rays.steps))
    return EdgeFit(fitted, found, counts)


def visible_lengths(start: Array, directions: Array, shape: tuple[int, int]) -> Array:
    """Distances (n,) [px] from ``start`` (2,) inside the image along unit ``directions`` (n, 2) to the image
    border (0 when ``start`` is outside)."""
    height, width = shape
    limit = np.array([width - 1.0, height - 1.0])
    with np.errstate(divide="ignore", invalid="ignore"):
        to_border = np.where(directions > 1e-12, (limit - start) / directions,
                             np.where(directions < -1e-12, -start / directions, np.inf))
    return np.clip(to_border.min(axis=1), 0.0, None)


def rays_between(image: np.ndarray, start: Array, ends: Array, probe_px: float = 5.0) -> Rays:
    """The rays from ``start`` (2,) to ``ends`` (n, 2) [px], cut at the image border, with the grey step
    across each measured in ``image`` (median over points along it of the grey difference ``probe_px`` either
    side)."""
    start = np.asarray(start, dtype=float)
    direction = (ends - start) / np.linalg.norm(ends - start, axis=1)[:, None]  # (n, 2)
    normal = -perpendicular(direction)  # (d_y, −d_x): the line's (a, b), so that (−b, a) = d
    lines = np.column_stack([normal, -(normal @ start)])
    lengths = np.minimum(np.linalg.norm(ends - start, axis=1), visible_lengths(start, direction, image.shape[:2]))
    along = start + (np.linspace(0.2, 0.9, 16)[None, :, None] * lengths[:, None, None]) * direction[:, None, :]
    across = probe_px * normal[:, None, :]
    steps = np.median(grey_at(image, along + across) - grey_at(image, along - across), axis=1)
    return Rays(lines, start, lengths, steps)
