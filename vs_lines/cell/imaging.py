"""Image formation on top of the ideal render: what a real camera adds to every frame.

``exposure`` scales the irradiance (a gain: 0.6 is under-exposed, > 1 saturates), then sensor noise of
``noise_sigma`` grey levels (Gaussian, fresh every frame, seeded) is added and the result quantised back to
8 bits. Applied to every eye-in-hand frame, teaching included.
"""

from __future__ import annotations

import numpy as np


def form_image(image: np.ndarray, noise_sigma: float, exposure: float, rng: np.random.Generator) -> np.ndarray:
    """The frame (H, W, 3) uint8 a camera with this exposure and noise would give of the render ``image``."""
    if noise_sigma == 0 and exposure == 1:
        return image
    signal = image.astype(np.float32) * np.float32(exposure)
    if noise_sigma > 0:
        signal += rng.normal(0.0, noise_sigma, size=image.shape).astype(np.float32)
    return np.clip(np.rint(signal), 0, 255).astype(np.uint8)
