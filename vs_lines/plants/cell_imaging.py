"""Image formation in the cell: from the ideal render to the frame a real camera gives
(:mod:`vs_lines.model.imaging` has the settings, the order of the steps and the presets).

Distortion: the ideal render is taken wider than the image, with the same focal length
(:class:`LensMap`), so that every pixel of the distorted image has its ideal point inside it; each output pixel
p_d then takes the render's grey at K' · undistort(K⁻¹ p_d) (``cv2.remap``, bilinear), K' the render's
intrinsics (the image's principal point shifted by the margin). The float map is kept: OpenCV's fixed-point form
(``cv2.convertMaps``, 1/32-pixel interpolation weights) remaps about 1 ms faster, and its edges are the float
map's within 0.007 px, but it moved the laser spot by 0.014 px on the harsh lens's test view, three times the
spot's own noise (0.003–0.005 px).

Each step's time is kept when asked (``timing``): ``lens``, ``blur``, ``exposure``, ``noise``, ``quantise``,
``jpeg`` [ms]; the cell plant reports their medians per servo cycle as ``timing_ms.formation_<step>``.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import cv2
import numpy as np

from vs_lines.geometry.distortion import (
    normalized_to_pixels,
    pixels_to_normalized,
    render_margin,
    undistort,
)
from vs_lines.geometry.vectors import Array
from vs_lines.model.imaging import MID_GREY, READ_SHARE, Imaging
from vs_lines.vision.image import encode_jpeg


class LensMap(NamedTuple):
    """Where each pixel of the distorted width × height image comes from in the wide ideal render.

    Attributes:
        map_x, map_y: (H, W) float32 render pixel coordinates of each output pixel [px].
        size: (width, height) of the ideal render [px], centred on the image (same focal length and principal
            point offset: :func:`vs_lines.cell.make_renderer` with ``wide``).
    """

    map_x: np.ndarray
    map_y: np.ndarray
    size: tuple[int, int]


def lens_map(K: Array, width: int, height: int, coefficients: tuple[float, ...]) -> LensMap:
    """The map of a width × height image with intrinsics K (3, 3) and distortion ``coefficients``
    (k1, k2, p1, p2, k3)."""
    mx, my = render_margin(coefficients, K, width, height)
    u, v = np.meshgrid(np.arange(width, dtype=float), np.arange(height, dtype=float))
    pu, pv = normalized_to_pixels(K, *undistort(*pixels_to_normalized(K, u, v), coefficients))
    return LensMap((pu + mx).astype(np.float32), (pv + my).astype(np.float32), (width + 2 * mx, height + 2 * my))


def sensor_noise(signal: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Shot plus read noise (same shape as ``signal`` [grey levels], float32): variance
    σ² (READ_SHARE + (1 − READ_SHARE) s / MID_GREY), i.e. σ at mid-grey, σ √READ_SHARE in the dark.

    The normal deviates are OpenCV's (``cv2.randn``, 3–4× faster than numpy's), its generator seeded from
    ``rng`` for each frame: the noise is fresh every frame and the same for the same seed."""
    variance = np.multiply(signal, np.float32(sigma * sigma * (1.0 - READ_SHARE) / MID_GREY))
    variance += np.float32(sigma * sigma * READ_SHARE)
    cv2.sqrt(variance, variance)
    cv2.setRNGSeed(int(rng.integers(2**31)))
    # one channel, every deviate N(0, 1)
    noise = cv2.randn(np.empty(signal.size, np.float32), np.zeros(1), np.ones(1)).reshape(signal.shape)
    noise *= variance
    return noise


def jpeg_round_trip(image: np.ndarray, quality: int) -> np.ndarray:
    """The RGB ``image`` (H, W, 3) uint8 after JPEG encoding at ``quality`` and decoding."""
    encoded = encode_jpeg(image, quality)
    if encoded is None:  # OpenCV always encodes a uint8 RGB image; kept explicit rather than silent
        raise RuntimeError("JPEG encoding failed")
    decoded = cv2.imdecode(np.frombuffer(encoded, np.uint8), cv2.IMREAD_COLOR)
    if decoded is None:
        raise RuntimeError("JPEG decoding failed")
    return np.ascontiguousarray(decoded[..., ::-1])


def form_image(render: np.ndarray, imaging: Imaging, lens: LensMap | None, rng: np.random.Generator,
               timing: dict[str, float] | None = None) -> np.ndarray:
    """The frame (H, W, 3) uint8 the camera gives of the ideal ``render`` (the wide one when ``lens``); each
    step's duration [ms] in ``timing[step]`` when given."""
    ideal = (imaging.noise_sigma == 0 and imaging.exposure == 1 and imaging.blur_sigma_px == 0
             and imaging.jpeg_quality == 0)
    if lens is None and ideal:
        return render
    lap = _Laps(timing)
    if lens is not None:  # on the 8-bit render: as exact as the render, and a third faster than on floats
        render = cv2.remap(render, lens.map_x, lens.map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        lap("lens")
        if ideal:
            return render
    signal = render.astype(np.float32)
    if imaging.blur_sigma_px > 0:
        signal = np.asarray(cv2.GaussianBlur(signal, (0, 0), imaging.blur_sigma_px, borderType=cv2.BORDER_REPLICATE),
                            dtype=np.float32)
        lap("blur")
    if imaging.exposure != 1:
        signal *= np.float32(imaging.exposure)
        np.minimum(signal, 255.0, out=signal)
        lap("exposure")
    if imaging.noise_sigma > 0:
        signal += sensor_noise(signal, imaging.noise_sigma, rng)
        lap("noise")
    np.clip(np.rint(signal, out=signal), 0.0, 255.0, out=signal)
    frame = signal.astype(np.uint8)
    lap("quantise")
    if imaging.jpeg_quality > 0:
        frame = jpeg_round_trip(frame, imaging.jpeg_quality)
        lap("jpeg")
    return frame


class _Laps:
    """Each call sets ``timing[step]`` to the time since the last one [ms] (nothing without a ``timing``)."""

    def __init__(self, timing: dict[str, float] | None) -> None:
        self.timing, self.last = timing, time.perf_counter()

    def __call__(self, step: str) -> None:
        if self.timing is not None:
            now = time.perf_counter()
            self.timing[step] = (now - self.last) * 1e3
            self.last = now
