"""Image formation of the eye-in-hand camera: the lens model is OpenCV's, a distorted edge is curved in the
image and straight after the vision's undistortion, defocus, sensor noise and JPEG do what they say, frames
arrive ``latency_cycles`` late (and fresh after a move), and [imaging] presets parse, override and refuse bad
values by name."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines.cli import main
from vs_lines.config.scenario import load_scenario
from vs_lines.errors import ScenarioError
from vs_lines.geometry import intrinsics, project
from vs_lines.geometry.distortion import distort, folds, normalized_to_pixels, undistort
from vs_lines.geometry.se3 import make_pose, so3_exp
from vs_lines.loop.setups import cell_config, cell_loop
from vs_lines.model.imaging import PRESETS, Imaging
from vs_lines.plants import cell_run
from vs_lines.plants.cell_camera import Camera
from vs_lines.plants.cell_imaging import form_image
from vs_lines.vision import Tracker

K = intrinsics(60.0, 640, 480)
HARSH_LENS = PRESETS["harsh"]["distortion"]


def test_distortion_is_opencvs_model_and_undistort_inverts_it(rng):
    """distort() agrees with cv2.projectPoints to 1e-12 (radial and tangential terms), undistort() inverts it."""
    coefficients = np.array([-0.25, 0.08, 0.002, -0.003, 0.01])
    x, y = rng.uniform(-0.8, 0.8, 200), rng.uniform(-0.6, 0.6, 200)
    xd, yd = distort(x, y, coefficients)
    points, _ = cv2.projectPoints(np.column_stack([x, y, np.ones_like(x)]), np.zeros(3), np.zeros(3), np.eye(3),
                                  coefficients)
    assert np.abs(points[:, 0] - np.column_stack([xd, yd])).max() < 1e-12
    xu, yu = undistort(xd, yd, coefficients)
    assert max(np.abs(xu - x).max(), np.abs(yu - y).max()) < 1e-10


def test_a_lens_that_folds_inside_the_image_is_detected():
    """k1 = −0.25 alone folds over before the corners of a 60° image; with the harsh preset's k2 it does not."""
    assert folds((-0.25, 0.0, 0.0, 0.0, 0.0), K, 640, 480) is not None
    assert folds(HARSH_LENS, K, 640, 480) is None and folds((-0.1, 0, 0, 0, 0), K, 640, 480) is None


def _edge_points(gt: vc.GroundTruth, k: int, count: int = 300) -> np.ndarray:
    """Points (count, 3) along true edge k in the camera frame [m]."""
    t = np.linspace(0.0, 1.0, count)[:, None]
    return gt.junction + t * (gt.edge_ends[k] - gt.junction)


def _inside(u: np.ndarray, v: np.ndarray, margin: float = 12.0) -> np.ndarray:
    return (u > margin) & (u < 639 - margin) & (v > margin) & (v < 479 - margin)


@pytest.fixture(scope="module")
def distorted_view():
    """The default taught view turned so that the junction is 150 px off the image centre (edges through the
    centre stay straight under a radial distortion), through the harsh preset's lens (no noise, blur or JPEG):
    the frame, the ground truth and the session (closed after the module)."""
    config = vc.CellConfig(offscreen=(1024, 768))
    session = cell_run.open_session(config, "quality", Imaging(distortion=HARSH_LENS))
    cell_run.go_to(session, vc.default_desired_pose(config) @ make_pose(so3_exp(np.array([0.25, -0.3, 0.0])),
                                                                        np.zeros(3)))
    yield session.camera.frame(), vc.ground_truth(session.cell), session
    session.renderer.close()


def test_a_distorted_edge_is_curved_in_the_image(distorted_view):
    """The straight 3D edges not aimed at the image centre are imaged on curves: the distorted image of their
    visible part leaves its chord by more than 2 px (the lens model, at the true edge)."""
    _, gt, _ = distorted_view
    sagittas = []
    for k in range(3):
        p = _edge_points(gt, k)
        u, v = normalized_to_pixels(K, *distort(p[:, 0] / p[:, 2], p[:, 1] / p[:, 2], HARSH_LENS))
        keep = _inside(u, v)
        a, b = np.array([u[keep][0], v[keep][0]]), np.array([u[keep][-1], v[keep][-1]])
        normal = np.array([a[1] - b[1], b[0] - a[0]]) / np.linalg.norm(b - a)
        sagittas.append(np.abs((np.column_stack([u[keep], v[keep]]) - a) @ normal).max())
    assert sorted(sagittas)[1] > 2.0, sagittas


def test_the_vision_undistorts_the_edges_straight(distorted_view):
    """The tracker given the lens finds each edge on the true (ideal-pixel) line within 0.05 px on average and
    the spot within 0.2 px; the same frame read as a pinhole image puts a line ≥ 1 px off."""
    image, gt, _ = distorted_view

    def distances(lines: np.ndarray) -> np.ndarray:
        distances = []
        for k in range(3):
            p = _edge_points(gt, k)
            u, v = normalized_to_pixels(K, *distort(p[:, 0] / p[:, 2], p[:, 1] / p[:, 2], HARSH_LENS))
            ideal = project(K, p)[_inside(u, v)]
            distances.append(np.mean(np.abs(ideal @ lines[k, :2] + lines[k, 2])))
        return np.array(distances)

    undistorted = Tracker(K, distortion=HARSH_LENS).track(image)
    assert undistorted.ok, undistorted.message
    assert distances(undistorted.lines_px).mean() < 0.05
    assert np.linalg.norm(undistorted.spot_px - project(K, gt.laser_hit_camera)) < 0.2
    pinhole = Tracker(K).track(image)
    assert not pinhole.ok or distances(pinhole.lines_px).max() > 1.0


def test_defocus_blurs_a_step_as_a_gaussian():
    """A vertical step 50 → 200 between columns 31 and 32, blurred by σ = 1.5 px: each column's grey is
    50 + 150 Φ((x − 31.5)/σ) within 1 grey level."""
    image = np.full((16, 64, 3), 50, np.uint8)
    image[:, 32:] = 200
    blurred = form_image(image, Imaging(blur_sigma_px=1.5), None, np.random.default_rng(0))
    x = np.arange(64)
    expected = 50 + 150 * 0.5 * (1 + np.vectorize(math.erf)((x - 31.5) / (1.5 * math.sqrt(2))))
    assert np.abs(blurred[8, :, 0] - expected).max() <= 1.0


def test_each_formation_step_is_timed():
    """form_image reports the time of each step it took (the cell plant's timing_ms.formation_<step>), and
    only those: blur, noise, quantise here; the ideal camera takes none."""
    image = np.full((48, 64, 3), 90, np.uint8)
    timing: dict[str, float] = {}
    form_image(image, Imaging(blur_sigma_px=1.0, noise_sigma=2.0), None, np.random.default_rng(0), timing)
    assert set(timing) == {"blur", "noise", "quantise"} and all(ms >= 0.0 for ms in timing.values())
    untouched: dict[str, float] = {}
    assert form_image(image, Imaging(), None, np.random.default_rng(0), untouched) is image and not untouched


def test_sensor_noise_is_shot_plus_read_fresh_and_seeded():
    """σ = 4 at mid-grey: the spread at grey 40 and 200 is σ √(¼ + ¾ s/128) within 3 %, unbiased; two frames
    differ, the same seed repeats them."""
    imaging = Imaging(noise_sigma=4.0, seed=7)
    for level in (40, 200):
        flat = np.full((200, 200, 3), level, np.uint8)
        rng = np.random.default_rng(imaging.seed)
        first, second = (form_image(flat, imaging, None, rng).astype(float) for _ in range(2))
        expected = 4.0 * math.sqrt(0.25 + 0.75 * level / 128)
        assert abs(first.std() / expected - 1) < 0.03 and abs(first.mean() - level) < 0.05
        assert not np.array_equal(first, second)
        again = form_image(flat, imaging, None, np.random.default_rng(imaging.seed)).astype(float)
        assert np.array_equal(first, again)


def test_jpeg_compresses_with_loss_and_zero_is_off():
    """JPEG 70 changes a sharp image by a few grey levels on average; quality 0 leaves it as rendered."""
    image = np.full((64, 64, 3), 60, np.uint8)
    image[16:48, 20:44] = (220, 200, 180)
    compressed = form_image(image, Imaging(jpeg_quality=70), None, np.random.default_rng(0))
    difference = np.abs(compressed.astype(float) - image).mean()
    assert compressed.shape == image.shape and compressed.dtype == np.uint8 and 0.1 < difference < 5.0
    assert form_image(image, Imaging(), None, np.random.default_rng(0)) is image


def test_frames_arrive_latency_cycles_late_and_fresh_after_a_flush():
    """With latency 2, the junction measured in frame k is the one a camera without latency saw at k − 2 (the
    first frames: the pose the arm stood at); after a flush the frame is of the pose now. (Each frame is
    detected afresh: a tracker's result depends a little on the frames before.)"""
    config = vc.CellConfig()
    session = cell_run.open_session(config, "fast", render_ahead=False)  # the camera without latency
    q0 = cell_run.go_to(session, vc.default_desired_pose(config))
    late = Camera(session.cell, "fast", Imaging(latency_cycles=2), render_ahead=False)
    now, delayed = [], []
    for k in range(6):
        vc.set_joint_positions(session.cell, q0 + k * np.array([0.0, 0.0, 0.0, 0.01, 0.01, 0.0]))
        now.append(Tracker(K).track(session.camera.frame()).junction_px)
        delayed.append(Tracker(K).track(late.frame()).junction_px)
    assert min(np.linalg.norm(np.diff(now, axis=0), axis=1)) > 1.0  # the poses differ in the image
    for k in range(6):
        np.testing.assert_allclose(delayed[k], now[max(k - 2, 0)], atol=1e-9)
    late.flush()
    np.testing.assert_allclose(Tracker(K).track(late.frame()).junction_px, now[-1], atol=1e-9)
    late.close()
    session.renderer.close()


@pytest.mark.parametrize("latency", [0, 1])
def test_a_camera_rendering_ahead_delivers_each_frame_one_cycle_later(latency):
    """Rendering ahead (the next frame drawn while this one is measured) is the FIFO with latency + 1: the
    junction in frame k is the one a camera without latency saw at k − latency − 1; fresh after a flush."""
    config = vc.CellConfig()
    session = cell_run.open_session(config, "fast", render_ahead=False)  # the camera without latency
    q0 = cell_run.go_to(session, vc.default_desired_pose(config))
    ahead = Camera(session.cell, "fast", Imaging(latency_cycles=latency), render_ahead=True)
    assert ahead.delay == latency + 1
    now, delayed = [], []
    for k in range(5):
        vc.set_joint_positions(session.cell, q0 + k * np.array([0.0, 0.0, 0.0, 0.01, 0.01, 0.0]))
        now.append(Tracker(K).track(session.camera.frame()).junction_px)
        delayed.append(Tracker(K).track(ahead.frame()).junction_px)
    for k in range(5):
        np.testing.assert_allclose(delayed[k], now[max(k - latency - 1, 0)], atol=1e-9)
    ahead.flush()
    np.testing.assert_allclose(Tracker(K).track(ahead.frame()).junction_px, now[-1], atol=1e-9)
    ahead.close()
    session.renderer.close()


def write_scenario(tmp_path: Path, imaging: str) -> Path:
    """The translation scenario with an [imaging] section."""
    path = tmp_path / "imaging.toml"
    path.write_text(Path(load_scenario("translation").source).read_text() + f"\n[imaging]\n{imaging}\n")
    return path


def test_presets_parse_and_keys_override_them(tmp_path):
    """preset = "industrial" gives its values; a key the file sets replaces the preset's; the default is ideal."""
    assert load_scenario("translation").imaging() == Imaging()
    industrial = load_scenario(write_scenario(tmp_path, 'preset = "industrial"')).imaging(seed=3)
    assert industrial == Imaging(2.0, 1.0, 0.7, (-0.1, 0.0, 0.0, 0.0, 0.0), 0, 1, seed=3, preset="industrial")
    scenario = load_scenario(write_scenario(tmp_path, 'preset = "harsh"\nnoise_sigma = 3\nlatency_cycles = 0'))
    harsh = scenario.imaging()
    assert (harsh.noise_sigma, harsh.latency_cycles, harsh.jpeg_quality, harsh.exposure) == (3.0, 0, 70, 0.6)
    assert cell_loop(scenario, seed=5).imaging == scenario.imaging(seed=5)
    assert cell_config(scenario).offscreen[0] > 640  # room for the wide render the lens samples
    assert load_scenario("translation").with_imaging("industrial").imaging().latency_cycles == 1


@pytest.mark.parametrize(("imaging", "message"), [
    ('preset = "cheap"', r"\[imaging\] preset = 'cheap': must be one of ideal, industrial, harsh"),
    ("jpeg_quality = 101", r"\[imaging\] jpeg_quality = 101: must be an integer ≥ 0 and ≤ 100"),
    ("latency_cycles = 1.5", r"\[imaging\] latency_cycles = 1.5: must be an integer"),
    ("noise_sigma = -1", r"\[imaging\] noise_sigma = -1: must be a finite number ≥ 0"),
    ("exposure = 0", r"\[imaging\] exposure = 0: must be a finite number > 0"),
    ("distortion = [-0.1, 0]", r"\[imaging\] distortion = \[-0.1, 0\]: must be 5 finite numbers"),
    ("distortion = [-0.3, 0, 0, 0, 0]", r"\[imaging\] distortion = \[-0.3, 0.0, 0.0, 0.0, 0.0\]: must be one-to-one "
                                        r"over the 640×480 image.*positive k2"),
])
def test_bad_imaging_values_name_the_key_and_the_fix(tmp_path, imaging, message):
    """Each bad [imaging] value is refused with the file, the key, the value and what it must be."""
    path = write_scenario(tmp_path, imaging)
    with pytest.raises(ScenarioError, match=message):
        cell_loop(load_scenario(path))


def test_sweep_imaging_is_for_the_cell(tmp_path, capsys):
    """`vs-lines sweep --imaging harsh` in the kinematic simulator is refused with exit 2, naming the option."""
    code = main(["sweep", "--sim", "kinematic", "--imaging", "harsh", "--runs", "1",
                 "--results", str(tmp_path / "r.jsonl")])
    assert code == 2 and "--imaging" in capsys.readouterr().err
