"""Learning the laser's epipolar image line from spots recorded while moving (§4.2, Remark 3).

No laser-camera calibration: the spot of a laser rigidly linked to the camera always lies on one image line.
The learner records spots (e.g. while the camera moves along its view direction in front of the part) and
fits that line by total least squares (:func:`vs_lines.geometry.fit_laser_line`).
"""

from __future__ import annotations

import numpy as np

from vs_lines.geometry import LaserLine, fit_laser_line
from vs_lines.geometry.vectors import Array


class LaserLineLearner:
    """Collects spot positions [px] and fits the laser line; unseen (NaN) spots are ignored."""

    def __init__(self) -> None:
        self._spots: list[Array] = []

    def add(self, spot_px: Array) -> None:
        """Record one spot (2,) [px]; NaN spots are skipped."""
        spot = np.asarray(spot_px, dtype=float)
        if spot.shape == (2,) and np.all(np.isfinite(spot)):
            self._spots.append(spot)

    @property
    def count(self) -> int:
        """The number of spots recorded."""
        return len(self._spots)

    def fit(self, origin_px: Array | None = None, min_spread_px: float = 1.0) -> LaserLine:
        """The learned line; s = 0 at the projection of ``origin_px`` (e.g. the taught spot), else the first.

        Raises:
            VsLinesError: fewer than two spots, or spots spread over less than ``min_spread_px``.
        """
        return fit_laser_line(np.array(self._spots).reshape(-1, 2), origin_px, min_spread_px)
