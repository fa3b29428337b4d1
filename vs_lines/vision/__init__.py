"""Vision (OpenCV + numpy): detect and track the trihedron's three edges, their junction and the laser spot in
the eye-in-hand images, and compute the controller's :class:`~vs_lines.geometry.LineFeatures`: h̲_i (eq 16),
u̲_i (§4.4), u̲_l and the laser coordinate s along its learned image line (§4.2, Remark 3).

Typical use::

    tracker = Tracker(K)                   # identities from DEFAULT_SHADES until taught
    taught = tracker.track(desired_image)  # VisionResult: status, message, missing, features, pixels
    tracker.teach(desired_image, taught)   # these plate shades now fix the x, y, z identities
    learner = LaserLineLearner()
    for image in images_while_moving:      # any target: the spot stays on one image line
        learner.add(tracker.track(image).spot_px)
    tracker.laser_line = learner.fit(origin_px=taught.spot_px)   # s = 0 at the taught spot
    result = tracker.track(image)          # each cycle; result.features when result.ok
"""

from vs_lines.geometry.orientation import INSIDE_OCTANT, edge_orientations
from vs_lines.vision.config import (
    DetectConfig,
    EdgeConfig,
    ImageCheckConfig,
    SpotConfig,
    VisionConfig,
    VisionError,
)
from vs_lines.vision.identity import DEFAULT_SHADES, PlateShades
from vs_lines.vision.image import encode_jpeg, write_png
from vs_lines.vision.laser import LaserLineLearner
from vs_lines.vision.result import EDGE_NAMES, Status, VisionResult
from vs_lines.vision.tracker import Tracker

__all__ = [
    "DEFAULT_SHADES",
    "EDGE_NAMES",
    "INSIDE_OCTANT",
    "DetectConfig",
    "EdgeConfig",
    "ImageCheckConfig",
    "LaserLineLearner",
    "PlateShades",
    "SpotConfig",
    "Status",
    "Tracker",
    "VisionConfig",
    "VisionError",
    "VisionResult",
    "edge_orientations",
    "encode_jpeg",
    "write_png",
]
