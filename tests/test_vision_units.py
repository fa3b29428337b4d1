"""Unit tests of the vision building blocks on synthetic data: sub-pixel edges, robust line fits, the
junction, the spot centroid, laser-line learning, plate identities, detection of a drawn fork, validation."""

from __future__ import annotations

import math
import warnings

import cv2
import numpy as np
import pytest

from vs_lines.errors import VsLinesError
from vs_lines.geometry import LaserLine
from vs_lines.vision import DEFAULT_SHADES, DetectConfig, EdgeConfig, LaserLineLearner, PlateShades, VisionError
from vs_lines.vision.config import SpotConfig
from vs_lines.vision.detect import detect_forks
from vs_lines.vision.edges import edge_offsets, robust_fit_offsets
from vs_lines.vision.identity import identify, sector_shades
from vs_lines.vision.image import check_image
from vs_lines.vision.lens import Lens
from vs_lines.vision.lines2d import junction_point, line_through
from vs_lines.vision.spot import detect_spot, laser_band, track_spot


def blurred_step(edges: np.ndarray, low: float, high: float, sigma: float, half: int) -> np.ndarray:
    """Profiles (m, 2·half+1) sampled every pixel of steps low → high at positions ``edges`` (m,), each pixel
    the area average of a Gaussian-blurred step."""
    t = np.arange(-half, half + 1, dtype=float)
    fine = np.linspace(-0.5, 0.5, 41)
    x = (t[None, :, None] + fine[None, None, :] - edges[:, None, None]) / (sigma * math.sqrt(2.0))
    erf = np.vectorize(math.erf)(x)
    return low + (high - low) * 0.5 * (1.0 + erf.mean(axis=2))


@pytest.mark.parametrize("polarity", [1, -1])
def test_edge_offsets_locate_blurred_steps_to_a_hundredth_of_a_pixel(rng, polarity) -> None:
    """Steps at random sub-pixel positions in ±5 px, blur σ = 0.3–0.8 px: offsets within 0.01 px."""
    edges = rng.uniform(-5.0, 5.0, 200)
    low, high = (40.0, 200.0) if polarity > 0 else (200.0, 40.0)
    blurs = (0.3, 0.5, 0.65, 0.8)
    profiles = np.concatenate([blurred_step(edges[i::4], low, high, s, 11) for i, s in enumerate(blurs)])
    expected = np.concatenate([edges[i::4] for i in range(4)])
    offsets, valid, step = edge_offsets(profiles[:, ::polarity], 60.0)  # a falling step rises backwards
    offsets *= polarity
    assert valid.all() and np.allclose(step, abs(high - low), atol=1.0)
    assert np.max(np.abs(offsets - expected)) < 0.01


def test_edge_offsets_reject_steps_of_the_other_polarity_or_too_weak(rng) -> None:
    """A falling step searched as rising, or a step below the minimum, is not an edge."""
    profiles = blurred_step(rng.uniform(-2, 2, 10), 200.0, 40.0, 0.7, 11)
    assert not edge_offsets(profiles, np.full(10, 60.0))[1].any()
    weak = blurred_step(rng.uniform(-2, 2, 10), 100.0, 130.0, 0.7, 11)
    assert not edge_offsets(weak, np.full(10, 60.0))[1].any()


def test_robust_fit_recovers_lines_despite_a_quarter_of_outliers(rng) -> None:
    """Three offset profiles o = α + β s at shared abscissae, σ = 0.05 px noise, 25 % outliers 3–20 px off:
    lines within 0.05 px over 300 px (3 standard errors), no outlier kept; one valid point gives NaN."""
    alpha, beta = np.array([1.5, -4.0, 0.2]), np.array([0.02, -0.05, 0.0])
    s = np.sort(rng.uniform(10.0, 300.0, 48))
    offsets = alpha[:, None] + beta[:, None] * s + rng.normal(scale=0.05, size=(3, 48))
    bad = rng.random((3, 48)) < 0.25
    offsets[bad] += rng.choice([-1, 1], bad.sum()) * rng.uniform(3.0, 20.0, bad.sum())
    intercept, slope, inliers = robust_fit_offsets(s, offsets, np.ones((3, 48), dtype=bool), 3.0)
    ends = np.array([0.0, 300.0])
    assert np.max(np.abs((intercept[:, None] + slope[:, None] * ends) - (alpha[:, None] + beta[:, None] * ends))) < 0.05
    assert not np.any(inliers & bad)
    single = np.zeros((3, 48), dtype=bool)
    single[:, 0] = True
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        intercept, slope, _ = robust_fit_offsets(s, offsets, single, 3.0)
    assert np.all(np.isnan(slope))


def test_junction_point_is_the_common_point_of_three_lines() -> None:
    """Three lines through (123.4, 56.7) meet there to 1e-9 px."""
    point = np.array([123.4, 56.7])
    lines = np.array([line_through(point, np.array([math.cos(a), math.sin(a)])) for a in (0.3, 2.2, 4.1)])
    assert np.allclose(junction_point(lines), point, atol=1e-9)


def red_disc(centre: np.ndarray, radius: float, shape: tuple[int, int] = (120, 160)) -> np.ndarray:
    """A grey image with an anti-aliased red disc (8× supersampled area coverage)."""
    height, width = shape
    y, x = np.mgrid[0:height * 8, 0:width * 8] / 8.0 - 7.0 / 16.0
    inside = ((x - centre[0]) ** 2 + (y - centre[1]) ** 2 <= radius**2).astype(float)
    coverage = inside.reshape(height, 8, width, 8).mean(axis=(1, 3))
    image = np.empty((height, width, 3))
    image[...] = (90.0, 95.0, 100.0)
    image += coverage[..., None] * (np.array([255.0, 15.0, 15.0]) - image)
    return np.rint(image).astype(np.uint8)


def test_spot_centroid_is_sub_pixel_and_tracking_agrees_with_detection(rng) -> None:
    """Discs of radius 1.5–3 px at random sub-pixel centres: centroid within 0.05 px, tracked = detected."""
    config = SpotConfig()
    for _ in range(10):
        centre = rng.uniform([30.0, 30.0], [130.0, 90.0])
        image = red_disc(centre, rng.uniform(1.5, 3.0))
        spot = detect_spot(image, config)
        assert np.linalg.norm(spot.pixel - centre) < 0.05
        assert np.allclose(track_spot(image, centre + rng.uniform(-4, 4, 2), config).pixel, spot.pixel)
    assert np.all(np.isnan(detect_spot(np.full((120, 160, 3), 90, np.uint8), config).pixel))


def dim_spot_on_noise(rng, centre: np.ndarray, peak: float, sigma: float, decoy: np.ndarray | None = None,
                      shape: tuple[int, int] = (240, 320)) -> np.ndarray:
    """A grey image with Gaussian noise σ ``sigma`` [grey levels] and a blurred red spot whose redness peaks at
    ``peak``; a brighter red ``decoy`` disc elsewhere where given."""
    y, x = np.mgrid[0:shape[0], 0:shape[1]].astype(float)
    image = np.empty(shape + (3,))
    image[...] = (100.0, 105.0, 105.0)
    image[..., 0] += (peak + 5.0) * np.exp(-((x - centre[0]) ** 2 + (y - centre[1]) ** 2) / (2 * 3.0**2))
    if decoy is not None:
        image[..., 0] += 120.0 * ((x - decoy[0]) ** 2 + (y - decoy[1]) ** 2 <= 9.0)
    image += rng.normal(0.0, sigma, image.shape)
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def test_on_the_learned_laser_line_a_dim_spot_is_found_and_a_red_decoy_off_it_is_not(rng) -> None:
    """A spot of peak redness 40 (under the 60 threshold) in σ = 4 noise, with a brighter red disc 60 px off
    the laser line: the whole-image detection takes the decoy; the band's detection takes the spot, within
    0.3 px, its core above half its contrast (a threshold below 60), and tracking with that threshold keeps the
    spot (within 0.3 px), where tracking at 60 loses it."""
    config = SpotConfig()
    line = LaserLine(origin=np.array([40.0, 100.0]), direction=np.array([math.cos(0.1), math.sin(0.1)]))
    band = laser_band((240, 320), line)
    for s in (60.0, 150.0, 240.0):
        centre = line.origin + s * line.direction
        image = dim_spot_on_noise(rng, centre, 40.0, 4.0, decoy=centre + np.array([0.0, 60.0]))
        assert np.linalg.norm(detect_spot(image, config).pixel - (centre + [0.0, 60.0])) < 1.0  # the decoy
        spot = detect_spot(image, config, band)
        assert np.linalg.norm(spot.pixel - centre) < 0.3, (spot, centre)
        assert spot.threshold < config.min_redness
        tracked = track_spot(image, spot.pixel + 2.0, config, spot.threshold, band)
        assert np.linalg.norm(tracked.pixel - centre) < 0.3 and tracked.threshold == spot.threshold
        assert not np.linalg.norm(track_spot(image, spot.pixel + 2.0, config).pixel - centre) < 1.0  # at 60: lost
    quiet = dim_spot_on_noise(rng, np.array([-50.0, -50.0]), 0.0, 4.0)  # no spot: the noise is not one
    assert np.isnan(detect_spot(quiet, config, band).pixel).all()


def test_the_laser_band_follows_the_line_through_the_lens() -> None:
    """The band of a line in ideal pixels, seen through a barrel lens (k1 = −0.3), holds the image pixels of
    the line's points and not those 2 band widths away."""
    K = np.array([[300.0, 0.0, 160.0], [0.0, 300.0, 120.0], [0.0, 0.0, 1.0]])
    lens = Lens(K, (-0.3, 0.0, 0.0, 0.0, 0.0))
    line = LaserLine(origin=np.array([20.0, 30.0]), direction=np.array([0.8, 0.6]))
    band = laser_band((240, 320), line, lens)
    s = np.linspace(10.0, 300.0, 40)
    for offset, inside in ((0.0, 1), (40.0, 0)):
        ideal = line.origin + s[:, None] * line.direction + offset * np.array([-0.6, 0.8])
        x, y = lens.to_image(ideal[:, 0], ideal[:, 1])
        kept = (x >= 0) & (x < 319) & (y >= 0) & (y < 239)
        assert kept.sum() > 10
        assert np.all(band[np.round(y[kept]).astype(int), np.round(x[kept]).astype(int)] == inside)


def test_laser_line_learner_fits_the_spots_line_and_skips_unseen_spots(rng) -> None:
    """Spots on a known image line (σ = 0.05 px): direction within 0.05°, s grows along the motion, NaN spots
    skipped; fewer than two spots raise VsLinesError."""
    direction = np.array([math.cos(0.4), math.sin(0.4)])
    learner = LaserLineLearner()
    for s in np.linspace(-40.0, 60.0, 15):
        learner.add(np.array([320.0, 240.0]) + s * direction + rng.normal(scale=0.05, size=2))
        learner.add(np.array([np.nan, np.nan]))
    assert learner.count == 15
    line = learner.fit(origin_px=np.array([320.0, 240.0]))
    assert np.degrees(np.arccos(abs(line.direction @ direction))) < 0.05 and line.direction @ direction > 0
    assert abs(line.coordinate(np.array([320.0, 240.0]) + 10.0 * direction) - 10.0) < 0.05
    with pytest.raises(VsLinesError, match="at least two"):
        LaserLineLearner().fit()


def test_identify_finds_the_cyclic_shift_under_an_illumination_change() -> None:
    """Sector shades made from the default plates, any shift, × 0.8 or × 1.2: the shift is recovered."""
    for shift in range(3):
        sectors = DEFAULT_SHADES.rgb[[(j + 2 + shift) % 3 for j in range(3)]]
        for gain in (0.8, 1.0, 1.2):
            identity = identify(np.clip(gain * sectors, 0, 255), DEFAULT_SHADES)
            assert identity.shift == shift and identity.mismatch < 0.1
    assert identify(np.full((3, 3), 120.0), DEFAULT_SHADES).mismatch > DEFAULT_SHADES.max_mismatch


def draw_fork(junction: np.ndarray, angles_deg: tuple[float, float, float]) -> np.ndarray:
    """A 480×640 image of three anti-aliased sectors of the default shades meeting at ``junction``."""
    image = np.full((480, 640, 3), 60, np.uint8)
    rays = [junction + 900.0 * np.array([math.cos(math.radians(a)), math.sin(math.radians(a))]) for a in angles_deg]
    for k in range(3):
        polygon = np.array([junction, rays[k], rays[(k + 1) % 3]]) * 16
        cv2.fillPoly(image, [np.rint(polygon).astype(np.int32)], DEFAULT_SHADES.rgb[k].tolist(), cv2.LINE_AA, 4)
    return image


def test_detection_finds_a_drawn_fork_and_rejects_an_arrow() -> None:
    """A drawn fork (angles 120°, 110°, 130°) is found within 1 px; an arrow (one angle > 180°) is not."""
    junction = np.array([301.3, 222.6])
    forks, _ = detect_forks(draw_fork(junction, (-90.0, 30.0, 140.0)), DetectConfig())
    assert forks and np.linalg.norm(forks[0].point - junction) < 1.0
    arrow, _ = detect_forks(draw_fork(junction, (-90.0, -30.0, 10.0)), DetectConfig())
    assert all(np.linalg.norm(fork.point - junction) > 5.0 for fork in arrow)


def test_invalid_settings_and_images_raise_vision_errors_that_say_why() -> None:
    """Bad configuration values, plate shades and image shapes raise VisionError naming the value."""
    with pytest.raises(VisionError, match=r"^search_px = 2: must be an integer ≥ 3 \[px\]$"):
        EdgeConfig(search_px=2)
    with pytest.raises(VisionError, match=r"^EdgeConfig needs samples ≥ min_inliers, got samples=4, min_inliers=8$"):
        EdgeConfig(samples=4)
    with pytest.raises(VisionError, match=r"^scale = 0.0: must be a finite number > 0 and ≤ 1$"):
        DetectConfig(scale=0.0)
    with pytest.raises(VisionError, match=r"^min_angle_deg = 120.0: must be a finite number > 0 and < 120 \[deg\]$"):
        DetectConfig(min_angle_deg=120.0)
    with pytest.raises(VisionError, match=r"^window_px = 0: must be an integer ≥ 1 \[px\]$"):
        SpotConfig(window_px=0)
    with pytest.raises(VisionError, match=r"\(3, 3\)"):
        PlateShades(np.zeros((2, 3)))
    with pytest.raises(VisionError, match=r"shape \(H, W, 3\), dtype uint8"):
        check_image(np.zeros((480, 640), np.uint8))
    with pytest.raises(VisionError, match="float64"):
        check_image(np.zeros((480, 640, 3)))


def test_robust_fit_ignores_bunched_one_sided_outliers(rng) -> None:
    """Three runs of points 1.5–3 px to one side (30 % of the line, as tack welds on a seam put them) leave the
    fit within 0.05 px (3 standard errors) of the true line and keep none of them: the repeated-median start
    is not pulled toward them."""
    alpha, beta = np.array([0.4, -1.0, 2.0]), np.array([0.3, -0.2, 0.0])
    u = np.linspace(0.0, 1.0, 40)
    offsets = alpha[:, None] + beta[:, None] * u + rng.normal(scale=0.05, size=(3, 40))
    bad = np.zeros((3, 40), dtype=bool)
    for start in (6, 18, 31):
        bad[:, start:start + 4] = True
    offsets[bad] += rng.uniform(1.5, 3.0, bad.sum())
    intercept, slope, inliers = robust_fit_offsets(u, offsets, np.ones((3, 40), dtype=bool), 3.0)
    fitted = intercept[:, None] + slope[:, None] * u
    assert np.max(np.abs(fitted - (alpha[:, None] + beta[:, None] * u))) < 0.05
    assert not np.any(inliers & bad)


def test_plate_shades_leave_out_the_laser_spot_on_a_sector_bisector():
    """A spot 5 px wide sitting 20 px out on a sector's bisector covers 3 of its 5 samples: their median is the
    spot's red unless the samples near the spot are left out, as the tracker does."""
    image = np.zeros((200, 200, 3), np.uint8)
    junction = np.array([100.0, 100.0])
    directions = np.array([[1.0, 0.0], [0.0, -1.0], [-1.0, 1.0]]) / np.array([[1.0], [1.0], [math.sqrt(2)]])
    image[...] = (90, 100, 110)
    theta = np.arctan2(directions[:, 1], directions[:, 0])
    middle = theta - 0.5 * np.mod(theta - theta[[1, 2, 0]], 2 * np.pi)
    spot = junction + 20.0 * np.array([np.cos(middle[0]), np.sin(middle[0])])
    cv2.circle(image, tuple(int(v) for v in np.rint(spot)), 6, (255, 20, 20), -1)
    spotted = sector_shades(image, junction, directions)
    clean = sector_shades(image, junction, directions, spot, 9.0)
    assert spotted[0, 0] == 255  # the spot taken for the plate
    np.testing.assert_allclose(clean, [[90, 100, 110]] * 3)
