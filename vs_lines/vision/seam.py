"""One seam seen up close while welding: its image line, tracked by moving edges (§4.3) over a fixed stretch of
the image ahead of the torch, and the laser spot beside it.

The stretch is where the taught weld puts the seam near the laser spot (the part of the seam whose depth the
laser measures): the segment ``span`` (2, 2) [px], searched each frame along the line fitted in the last
frame. Lines are oriented in the travel direction; everything in ideal pixels of a pinhole camera K.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vs_lines.geometry.vectors import Array
from vs_lines.vision.config import EdgeConfig, SpotConfig
from vs_lines.vision.edges import Rays, rays_between, track_rays
from vs_lines.vision.features import oriented_normals
from vs_lines.vision.image import check_image
from vs_lines.vision.spot import NO_SPOT, edges_off_spot, track_spot


class SeamView(NamedTuple):
    """One frame: the seam's pixel line (3,) and the unit normal h̲ (3,) of its interpretation plane (eq 16),
    the spot (2,) [px]; NaN where not found, with ``message`` saying what was not."""

    line_px: Array
    h: Array
    spot_px: Array
    message: str

    @property
    def ok(self) -> bool:
        """Both the seam and the spot were found."""
        return not self.message


#: The seam tracker's edge search: the laser spot is large up close (its radius f r / Z ≈ 28 px at the weld's
#: 12 cm, 66 px at 5 cm), so the edge samples keep at least this far from it, farther from a larger spot
#: (:func:`~vs_lines.vision.spot.skip_radius`).
SEAM_EDGES = EdgeConfig(spot_skip_px=45.0)
#: The spot up close covers thousands of pixels: a window that holds it whole from 5 cm.
SEAM_SPOT = SpotConfig(window_px=80, max_pixels=25000)
#: [px] a stretch cut by the image border keeps this margin; shorter than ``_MIN_SPAN_PX`` it has left the image.
_BORDER_PX, _MIN_SPAN_PX = 12.0, 40.0
#: [grey levels] the least step across the seam at the taught place for it to be taken as the seam.
MIN_STEP = 8.0


def clip_segment(ends: Array, width: int, height: int, margin: float) -> Array | None:
    """The part (2, 2) of the segment ``ends`` (2, 2) [px] inside the image less ``margin``, or None
    (Liang-Barsky)."""
    start, delta = ends[0], ends[1] - ends[0]
    low, high = 0.0, 1.0
    for axis, size in ((0, width), (1, height)):
        for bound, sign in ((margin, -1.0), (size - 1.0 - margin, 1.0)):
            p = sign * delta[axis]
            q = sign * (bound - start[axis])
            if p == 0.0:
                if q < 0.0:
                    return None
                continue
            r = q / p
            low, high = (max(low, r), high) if p < 0.0 else (low, min(high, r))
    return None if low >= high else np.stack([start + low * delta, start + high * delta])


class SeamTracker:
    """Tracks one seam's image line over ``span`` and the laser spot, with the camera's K (3, 3) [px]."""

    def __init__(self, K: Array, span: Array, spot_px: Array, edges: EdgeConfig | None = None,
                 spot: SpotConfig | None = None) -> None:
        self.K = np.asarray(K, dtype=float)
        self.span = np.asarray(span, dtype=float)
        self.edges, self.spot_config = edges or SEAM_EDGES, spot or SEAM_SPOT
        self._line: Array | None = None
        self._step = 0.0
        self._spot = np.asarray(spot_px, dtype=float)
        self._lost = "the seam's line was lost"

    def start(self, image: np.ndarray) -> None:
        """Take the seam to be along ``span`` now and measure its grey-level step (the edge's polarity)."""
        image = check_image(image)
        span = clip_segment(self.span, image.shape[1], image.shape[0], _BORDER_PX)
        span = self.span if span is None else span
        rays = rays_between(image, span[0], span[1:])
        self._line, self._step = rays.lines[0], float(rays.steps[0])
        if abs(self._step) < MIN_STEP:  # no edge there: the seam is not where the cell believes
            self._line = np.full(3, np.nan)
            self._lost = f"no seam where the cell believes it (a grey step of {abs(self._step):.1f} across it)"

    def track(self, image: np.ndarray) -> SeamView:
        """One frame: the seam's line and the spot; a lost line is not tracked further (NaN from then on)."""
        image = check_image(image)
        spot = track_spot(image, self._spot, self.spot_config) if np.isfinite(self._spot).all() else NO_SPOT
        self._spot = spot.pixel
        if self._line is None or not np.isfinite(self._line).all():
            return self._view(np.full(3, np.nan), spot.pixel, self._lost)
        normal, offset = self._line[:2], self._line[2]
        on_line = self.span - (self.span @ normal + offset)[:, None] * normal  # the span's ends on the last line
        ends = clip_segment(on_line, image.shape[1], image.shape[0], _BORDER_PX)
        if ends is None or np.linalg.norm(ends[1] - ends[0]) < _MIN_SPAN_PX:
            self._line = np.full(3, np.nan)
            return self._view(self._line, spot.pixel, "the seam left the image")
        rays = Rays(self._line[None], ends[0], np.array([np.linalg.norm(ends[1] - ends[0])]), np.array([self._step]))
        fit = track_rays(image, rays, edges_off_spot(self.edges, spot), spot.pixel)
        self._line = fit.rays.lines[0]
        message = "" if fit.found[0] else f"the seam's line was not found ({int(fit.inliers[0])} edge points)"
        if not message and not np.isfinite(spot.pixel).all():
            message = "the laser spot was not found"
        return self._view(self._line, spot.pixel, message)

    def _view(self, line: Array, spot_px: Array, message: str) -> SeamView:
        h = oriented_normals(line[None], self.K)[0] if np.isfinite(line).all() else np.full(3, np.nan)
        return SeamView(line.copy(), h, spot_px.copy(), message)
