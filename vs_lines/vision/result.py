"""What one frame of vision returns: a status saying what was seen and what is missing, and the features."""

from __future__ import annotations

from enum import StrEnum
from typing import NamedTuple

import numpy as np

from vs_lines.geometry import LineFeatures
from vs_lines.geometry.vectors import Array

EDGE_NAMES = ("edge x", "edge y", "edge z")


class Status(StrEnum):
    """The outcome of one frame."""

    TRACKED = "tracked"  #: the three edges and the junction followed from the previous frame
    DETECTED = "detected"  #: found anew in the whole image (first frame, or after a loss)
    PARTIAL = "partial"  #: fewer than three edges: the features are NaN, ``missing`` names what is not seen
    NO_TRIHEDRON = "no trihedron"  #: no junction of three edges in the image
    BAD_IMAGE = "bad image"  #: black, saturated or featureless image (see ``message``)


class VisionResult(NamedTuple):
    """One frame's measurement.

    Attributes:
        status: see :class:`Status`; the features are valid iff ``ok``.
        message: one line for people, e.g. "edge z lost, 2 of 3 edges seen; laser spot not seen".
        missing: what is not seen, among "trihedron", "edge x", "edge y", "edge z", "junction" (the tracked
            edges no longer form a consistent fork) and "laser spot".
        features: the controller's LineFeatures (n = 3, x, y, z order, oriented outward); NaN where missing.
        lines_px: (3, 3) pixel lines l_i (unit (a, b); lᵀ(x, y, 1) is a distance [px]), direction (−b, a)
            outward from the junction; NaN rows where missing.
        junction_px: (2,) [px] least-squares intersection of the three lines.
        spot_px: (2,) laser spot centroid [px], NaN when not seen.
        lengths_px: (3,) visible length of each edge from the junction [px].
    """

    status: Status
    message: str
    missing: tuple[str, ...]
    features: LineFeatures
    lines_px: Array
    junction_px: Array
    spot_px: Array
    lengths_px: Array

    @property
    def ok(self) -> bool:
        """True when the three edges and the junction are measured (the laser spot may still be missing)."""
        return self.status in (Status.TRACKED, Status.DETECTED)


def failure(status: Status, message: str, missing: tuple[str, ...], spot_px: Array | None = None,
            features: LineFeatures | None = None) -> VisionResult:
    """A result with no valid lines."""
    nan3 = np.full((3, 3), np.nan)
    if features is None:
        features = LineFeatures(h=nan3, u=nan3, junction=np.full(3, np.nan), laser=np.array(np.nan))
    spot = np.full(2, np.nan) if spot_px is None else spot_px
    return VisionResult(status, message, missing, features, nan3, np.full(2, np.nan), spot, np.full(3, np.nan))


def vision_segments(lines_px: Array, junction_px: Array, lengths_px: Array) -> Array:
    """The edges as the vision sees them: from the junction outward along each line's direction (−b, a) by its
    visible length; (n, 2, 2) [px], NaN for lost edges."""
    directions = np.stack([-lines_px[:, 1], lines_px[:, 0]], axis=-1)
    ends = junction_px + lengths_px[:, None] * directions
    return np.stack([np.broadcast_to(junction_px, ends.shape), ends], axis=1)
