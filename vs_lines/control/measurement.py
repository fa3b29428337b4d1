"""What a plant measures in one cycle, as every control law consumes it.

The paper's law needs the line features only (:class:`~vs_lines.geometry.LineFeatures`). The baselines need
more: the points of point IBVS with their depths, the line depths of the (ρ, θ) interaction matrices, the pose
of PBVS. A plant fills those a law asks for (:attr:`vs_lines.control.laws.LawSpec.needs`) and leaves the rest
NaN; where a value comes from (ground truth in the ideal simulator, an estimate from the image and the
calibrated laser in the cell) is the plant's to say, and the comparison tables name it.

All quantities in the camera frame (x right, y down, z forward), SI units; leading dimensions (B) are
independent runs.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vs_lines.geometry.features import LineFeatures
from vs_lines.geometry.vectors import Array

#: What a law may ask of a plant besides the line features.
NEEDS = ("points", "line_depth", "pose")


class Measurement(NamedTuple):
    """One cycle's measurement of B runs.

    Attributes:
        features: h̲_i, u̲_i (B, n, 3), u̲_l (B, 3), s (B,) [px]; NaN where not measured.
        spot_px: (B, 2) laser spot in the image [px], NaN when not seen.
        points_xy: (B, m, 2) point features in normalized image coordinates (point IBVS).
        points_depth: (B, m) their depths Z [m].
        line_depth: (B, n) line depths h_i [m] (distance from the optical centre, Prop. 1).
        T_camera_part: (B, 4, 4) pose of the part in the camera frame (PBVS).
    """

    features: LineFeatures
    spot_px: Array
    points_xy: Array
    points_depth: Array
    line_depth: Array
    T_camera_part: Array


def unmeasured(batch: int, n_lines: int, n_points: int = 0) -> dict[str, Array]:
    """NaN placeholders for the optional fields of a :class:`Measurement` of ``batch`` runs."""
    return {
        "points_xy": np.full((batch, n_points, 2), np.nan),
        "points_depth": np.full((batch, n_points), np.nan),
        "line_depth": np.full((batch, n_lines), np.nan),
        "T_camera_part": np.full((batch, 4, 4), np.nan),
    }
