"""The camera's lens distortion as the vision undoes it: between *ideal* pixels (the pinhole camera K, where
the trihedron's edges are straight lines) and *image* pixels (where a distorting lens put them).

The vision works in ideal pixels throughout. Tracking samples the image at the distorted positions of its
ideal search points (:meth:`Lens.to_image`, then one bilinear interpolation), so an edge's profile is that of
the undistorted image without ever forming it; detection (rare: the first frame, after a loss) runs on the
undistorted image (:meth:`Lens.undistorted`, ``cv2.remap``); the laser spot is located in the image and its
centroid undistorted (:meth:`Lens.to_ideal`). The model is :mod:`vs_lines.geometry.distortion`'s (OpenCV's).
"""

from __future__ import annotations

import cv2
import numpy as np

from vs_lines.geometry.distortion import distort, normalized_to_pixels, pixels_to_normalized, undistort
from vs_lines.geometry.vectors import Array


class Lens:
    """The distortion ``coefficients`` (k1, k2, p1, p2, k3) of a camera with intrinsics K (3, 3) [px]."""

    def __init__(self, K: Array, coefficients: tuple[float, ...] | Array) -> None:
        self.K = np.asarray(K, dtype=float)
        self.coefficients = np.asarray(coefficients, dtype=float)
        self._maps: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}

    def to_image(self, x: Array, y: Array) -> tuple[Array, Array]:
        """Image pixels (any shape) of ideal pixels (x, y) [px]."""
        return normalized_to_pixels(self.K, *distort(*pixels_to_normalized(self.K, x, y), self.coefficients))

    def to_ideal(self, points: Array) -> Array:
        """Ideal pixels (..., 2) of image pixels ``points`` (..., 2) [px] (NaN stays NaN)."""
        points = np.asarray(points, dtype=float)
        x, y = normalized_to_pixels(self.K, *undistort(*pixels_to_normalized(self.K, points[..., 0], points[..., 1]),
                                                       self.coefficients))
        return np.stack([x, y], axis=-1)

    def undistorted(self, image: np.ndarray) -> np.ndarray:
        """The image (H, W, 3) as the pinhole camera K would have taken it (maps computed once per size)."""
        height, width = image.shape[:2]
        maps = self._maps.get((width, height))
        if maps is None:
            maps = cv2.initUndistortRectifyMap(self.K, self.coefficients, None, self.K, (width, height), cv2.CV_16SC2)
            self._maps[(width, height)] = maps
        return cv2.remap(image, maps[0], maps[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
