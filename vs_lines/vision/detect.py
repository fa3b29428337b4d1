"""Detection of the trihedron's junction and its three edges in a whole image, from LSD line segments.

A junction is a point from which three rays of segments leave (each segment's line passes near it and the
segment lies on one side of it). Seen from inside the octant, the image of an orthogonal trihedron is a *fork*:
every image angle between two of its edges exceeds 90° (§4.4: all d_ij = v̲_iᵀv̲_j < 0). That rejects the
plates' outer corners (L and arrow junctions) and the floor, arm and shadow edges.
"""

from __future__ import annotations

from typing import NamedTuple

import cv2
import numpy as np

from vs_lines.geometry.vectors import Array
from vs_lines.vision.config import DetectConfig

_LSD = cv2.createLineSegmentDetector()
_MERGE_PX = 3.0  # candidate junctions this close are examined once [px]


class Junction(NamedTuple):
    """A detected fork: the junction (2,) [px], unit ray directions (k, 2) in decreasing image angle, their
    supporting segment lengths (k,) [px] and reach (k,) [px] (farthest supporting point)."""

    point: Array
    directions: Array
    support: Array
    reach: Array


def segments(image: np.ndarray, config: DetectConfig) -> Array:
    """LSD segments (N, 4) (x0, y0, x1, y1) [px, full resolution] of at least ``min_length_px``, longest first,
    at most ``max_segments``."""
    grey = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    small = cv2.resize(grey, None, fx=config.scale, fy=config.scale, interpolation=cv2.INTER_AREA)
    found = _LSD.detect(small)[0]
    if found is None:
        return np.zeros((0, 4))
    segs = (found.reshape(-1, 4).astype(float) + 0.5) / config.scale - 0.5  # pixel centres at integers
    length = np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
    order = np.argsort(-length)
    return segs[order[length[order] >= config.min_length_px][: config.max_segments]]


def candidate_points(segs: Array, gap_px: float) -> Array:
    """Intersections (M, 2) [px] of segment pairs whose ends both lie within ``gap_px`` of them, one per
    ``_MERGE_PX`` grid cell."""
    p, q = segs[:, :2], segs[:, 2:]
    d = q - p
    i, j = np.triu_indices(len(segs), 1)
    cross = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
    sine = np.abs(cross) / (np.hypot(*d[i].T) * np.hypot(*d[j].T))
    ok = sine > np.sin(np.radians(20.0))
    i, j, cross = i[ok], j[ok], cross[ok]
    w = p[j] - p[i]
    t = (w[:, 0] * d[j, 1] - w[:, 1] * d[j, 0]) / cross
    x = p[i] + t[:, None] * d[i]
    near_i = np.minimum(np.hypot(*(x - p[i]).T), np.hypot(*(x - q[i]).T))
    near_j = np.minimum(np.hypot(*(x - p[j]).T), np.hypot(*(x - q[j]).T))
    x = x[(near_i < gap_px) & (near_j < gap_px)]
    _, first = np.unique(np.rint(x / _MERGE_PX).astype(np.int64), axis=0, return_index=True)
    return x[np.sort(first)]  # one candidate per _MERGE_PX cell


def rays_at(point: Array, segs: Array, config: DetectConfig) -> Junction:
    """The rays of segments leaving ``point`` (2,), grouped by direction (the longest segment's ray first)."""
    p, q = segs[:, :2] - point, segs[:, 2:] - point
    d = q - p
    length = np.hypot(d[:, 0], d[:, 1])
    distance = np.abs(p[:, 0] * d[:, 1] - p[:, 1] * d[:, 0]) / length  # of the point from each segment's line
    mid = 0.5 * (p + q)
    direction = mid / np.maximum(np.hypot(mid[:, 0], mid[:, 1]), 1e-9)[:, None]
    near = np.minimum(np.einsum("ij,ij->i", p, direction), np.einsum("ij,ij->i", q, direction))
    far = np.maximum(np.einsum("ij,ij->i", p, direction), np.einsum("ij,ij->i", q, direction))
    member = (distance < config.ray_tolerance_px) & (near > -config.overshoot_px) & (far > config.overshoot_px)
    return _group(direction[member], length[member], far[member], point, config)


def _group(direction: Array, length: Array, far: Array, point: Array, config: DetectConfig) -> Junction:
    """Segments (directions (m, 2), lengths, far ends [px]) grouped greedily, longest first, into rays whose
    directions agree within ``angle_tolerance_deg``; rays with less than ``min_ray_px`` of support dropped."""
    cos_tol = np.cos(np.radians(config.angle_tolerance_deg))
    groups: list[list[int]] = []
    for k in np.argsort(-length):
        for g in groups:
            if direction[g[0]] @ direction[k] > cos_tol:
                g.append(k)
                break
        else:
            groups.append([k])
    mean = [length[g] @ direction[g] for g in groups]
    dirs = np.array([m / np.linalg.norm(m) for m in mean]).reshape(-1, 2)
    support = np.array([length[g].sum() for g in groups])
    reach = np.array([far[g].max() for g in groups])
    keep = support >= config.min_ray_px
    return Junction(point, dirs[keep], support[keep], reach[keep])


def best_fork(junction: Junction, config: DetectConfig) -> Junction | None:
    """The three strongest rays of ``junction`` that make a fork (every angle > ``min_angle_deg``), sorted
    by decreasing image angle atan2(y, x), or None."""
    k = len(junction.support)
    best, best_score = None, 0.0
    cos_max = np.cos(np.radians(config.min_angle_deg))
    for a in range(k):
        for b in range(a + 1, k):
            for c in range(b + 1, k):
                idx = [a, b, c]
                d = junction.directions[idx]
                if np.max((d @ d.T)[np.triu_indices(3, 1)]) < cos_max:
                    score = junction.support[idx].min()
                    if score > best_score:
                        best, best_score = idx, score
    if best is None:
        return None
    order = np.array(best)[np.argsort(-np.arctan2(junction.directions[best, 1], junction.directions[best, 0]))]
    return Junction(junction.point, junction.directions[order], junction.support[order], junction.reach[order])


def detect_forks(image: np.ndarray, config: DetectConfig) -> tuple[list[Junction], int]:
    """The forks in ``image``, strongest first (one per place), and the largest number of rays found at any
    candidate junction (to tell 'no trihedron' from 'only two lines')."""
    segs = segments(image, config)
    if len(segs) < 2:
        return [], min(len(segs), 1)
    forks: list[Junction] = []
    most_rays = 1
    for point in candidate_points(segs, config.gap_px):
        junction = rays_at(point, segs, config)
        most_rays = max(most_rays, len(junction.support))
        fork = best_fork(junction, config) if len(junction.support) >= 3 else None
        if fork is not None:
            forks.append(fork)
    forks.sort(key=lambda fork: -fork.support.min())
    unique: list[Junction] = []
    for fork in forks:
        if all(np.hypot(*(fork.point - other.point)) > config.gap_px for other in unique):
            unique.append(fork)
    return unique, most_rays
