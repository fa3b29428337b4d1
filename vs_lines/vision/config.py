"""Configuration of the vision pipeline as frozen, validated dataclasses.

Units: pixels [px] for image distances, degrees [deg] for user-facing angles, grey levels [0, 255] for
intensities.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vs_lines.errors import VsLinesError


class VisionError(VsLinesError, ValueError):
    """A vision input or setting is invalid (image shape, intrinsics, configuration value)."""


def _positive(owner: str, name: str, value: float) -> None:
    if not value > 0:
        raise VisionError(f"{owner}.{name} must be > 0, got {value!r}")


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
        for name in ("search_px", "samples", "junction_skip_px", "border_px", "min_contrast", "min_inliers",
                     "outlier_px"):
            _positive("EdgeConfig", name, getattr(self, name))
        if self.search_px < 3 or self.samples < self.min_inliers:
            raise VisionError("EdgeConfig needs search_px ≥ 3 and samples ≥ min_inliers, got "
                              f"search_px={self.search_px}, samples={self.samples}, min_inliers={self.min_inliers}")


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
        for name in ("scale", "min_length_px", "max_segments", "ray_tolerance_px", "overshoot_px", "gap_px",
                     "angle_tolerance_deg",
                     "min_ray_px", "min_angle_deg"):
            _positive("DetectConfig", name, getattr(self, name))
        if self.scale > 1.0 or self.min_angle_deg >= 120.0:
            raise VisionError(f"DetectConfig needs scale ≤ 1 and min_angle_deg < 120, got scale={self.scale}, "
                              f"min_angle_deg={self.min_angle_deg}")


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
        for name in ("min_redness", "window_px", "min_pixels", "max_pixels"):
            _positive("SpotConfig", name, getattr(self, name))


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
