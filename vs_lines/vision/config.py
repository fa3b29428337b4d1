"""Configuration of the vision pipeline as frozen, validated dataclasses.

Units: pixels [px] for image distances, degrees [deg] for user-facing angles, grey levels [0, 255] for
intensities.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vs_lines.errors import VsLinesError
from vs_lines.validation import Spec, check_fields


class VisionError(VsLinesError, ValueError):
    """A vision input or setting is invalid (image shape, intrinsics, configuration value)."""


_COUNT = Spec("int", low=1)  # a number of points, segments or pixels
_PX = Spec("float", low=0.0, open_low=True, unit="px")  # a distance in the image
_POSITIVE = Spec("float", low=0.0, open_low=True)

#: Ranges of :class:`EdgeConfig`'s fields.
EDGE_FIELDS = {
    "search_px": Spec("int", low=3, unit="px"),
    "samples": _COUNT,
    "junction_skip_px": _PX,
    "border_px": _PX,
    "spot_skip_px": Spec("float", unit="px"),
    "min_contrast": _POSITIVE,
    "min_inliers": _COUNT,
    "outlier_px": _POSITIVE,
}
#: Ranges of :class:`DetectConfig`'s fields.
DETECT_FIELDS = {
    "scale": Spec("float", low=0.0, high=1.0, open_low=True),
    "min_length_px": _PX,
    "max_segments": _COUNT,
    "ray_tolerance_px": _PX,
    "overshoot_px": _PX,
    "gap_px": _PX,
    "angle_tolerance_deg": Spec("float", low=0.0, open_low=True, unit="deg"),
    "min_ray_px": _PX,
    "min_angle_deg": Spec("float", low=0.0, high=120.0, open_low=True, open_high=True, unit="deg"),
}
#: Ranges of :class:`SpotConfig`'s fields.
SPOT_FIELDS = {
    "min_redness": _POSITIVE,
    "window_px": Spec("int", low=1, unit="px"),
    "min_pixels": _COUNT,
    "max_pixels": _COUNT,
}


@dataclass(frozen=True)
class EdgeConfig:
    """Moving-edges search along the normals of a predicted line (§4.3).

    Attributes:
        search_px: half-length of each normal search profile [px]: the largest image motion of a line between
            two frames that tracking follows.
        samples: number of sample points along each line.
        junction_skip_px: no samples closer than this to the junction (the three edges blur together there).
        border_px: no samples closer than this to the image border.
        spot_skip_px: no samples closer than this to the laser spot.
        min_contrast: smallest signed grey-level step accepted as the edge, as a fraction of the line's
            contrast learned at detection.
        min_inliers: fewest inlier edge points for a line to count as tracked.
        outlier_px: robust fit: residuals above this many robust standard deviations (and 0.5 px) are outliers.
    """

    search_px: int = 7
    samples: int = 40
    junction_skip_px: float = 10.0
    border_px: float = 4.0
    spot_skip_px: float = 9.0
    min_contrast: float = 0.4
    min_inliers: int = 8
    outlier_px: float = 3.0

    def __post_init__(self) -> None:
        check_fields(self, EDGE_FIELDS, VisionError)
        if self.samples < self.min_inliers:
            raise VisionError(f"EdgeConfig needs samples ≥ min_inliers, got samples={self.samples}, "
                              f"min_inliers={self.min_inliers}")


@dataclass(frozen=True)
class DetectConfig:
    """Detection of the trihedron in a whole image from LSD segments.

    Attributes:
        scale: the image is shrunk by this factor before segment detection (speed).
        min_length_px: shortest segment kept [px, full resolution].
        max_segments: longest segments kept for junction search.
        ray_tolerance_px: a segment belongs to a junction's ray when its line passes this close to the junction
            and it lies on one side of it, overshooting the junction by at most ``overshoot_px`` [px].
        overshoot_px: see ``ray_tolerance_px`` [px].
        gap_px: two segments propose a junction where their lines cross when both end within this distance
            of the crossing [px]; forks closer than this are one.
        angle_tolerance_deg: segments of one ray agree in direction within this angle [deg].
        min_ray_px: shortest total segment length along each of the three rays [px].
        min_angle_deg: smallest image angle between two rays [deg]: above 90° from inside the octant, close to
            90° for a view near a plate's plane (two edges nearly collinear), so a few degrees are allowed.
    """

    scale: float = 0.5
    min_length_px: float = 24.0
    max_segments: int = 40
    ray_tolerance_px: float = 4.0
    overshoot_px: float = 12.0
    gap_px: float = 40.0
    angle_tolerance_deg: float = 4.0
    min_ray_px: float = 40.0
    min_angle_deg: float = 85.0

    def __post_init__(self) -> None:
        check_fields(self, DETECT_FIELDS, VisionError)


@dataclass(frozen=True)
class SpotConfig:
    """The red laser spot: redness r = R − max(G, B) [grey levels] thresholded, then a weighted centroid.

    Attributes:
        min_redness: pixels redder than this belong to the spot.
        window_px: half-size of the tracking window around the predicted spot [px].
        min_pixels: fewest spot pixels for a detection.
        max_pixels: most spot pixels (a larger red area is not the spot).
    """

    min_redness: float = 60.0
    window_px: int = 14
    min_pixels: int = 2
    max_pixels: int = 900

    def __post_init__(self) -> None:
        check_fields(self, SPOT_FIELDS, VisionError)


@dataclass(frozen=True)
class ImageCheckConfig:
    """Whole-image sanity checks before any search.

    Attributes:
        black_level: an image whose 99th grey percentile is below this is black.
        saturated_level: an image whose 1st grey percentile is above this is saturated.
        min_spread: an image whose 1st-99th percentile spread is below this has no contrast.
    """

    black_level: float = 12.0
    saturated_level: float = 243.0
    min_spread: float = 12.0


@dataclass(frozen=True)
class VisionConfig:
    """All settings of :class:`vs_lines.vision.Tracker`."""

    edges: EdgeConfig = field(default_factory=EdgeConfig)
    detect: DetectConfig = field(default_factory=DetectConfig)
    spot: SpotConfig = field(default_factory=SpotConfig)
    image: ImageCheckConfig = field(default_factory=ImageCheckConfig)
