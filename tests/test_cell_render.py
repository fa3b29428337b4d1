"""Tests of rendering: ground-truth edges and laser hit, projected with K, land where the image shows them."""

import mujoco
import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.render import JITTER, _Accumulator, shift_samples
from vs_lines.cell.views import view_of_part
from vs_lines.geometry import project, so3_exp
from vs_lines.vision import Tracker

READY = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])


def bilinear(image: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Gray values at sub-pixel points (N, 2) (x, y), pixel centres at integers."""
    x0, y0 = np.floor(points[:, 0]).astype(int), np.floor(points[:, 1]).astype(int)
    fx, fy = points[:, 0] - x0, points[:, 1] - y0
    top = image[y0, x0] * (1 - fx) + image[y0, x0 + 1] * fx
    bottom = image[y0 + 1, x0] * (1 - fx) + image[y0 + 1, x0 + 1] * fx
    return top * (1 - fy) + bottom * fy


def edge_offsets(gray: np.ndarray, start: np.ndarray, end: np.ndarray, margin: float = 12.0) -> np.ndarray:
    """Signed distances [px] from the projected segment start→end to the rendered step edge, measured along
    normal profiles (midpoint crossing between the two plateaus) at points inside the image."""
    direction = (end - start) / np.linalg.norm(end - start)
    normal = np.array([-direction[1], direction[0]])
    offsets = []
    ts = np.linspace(-6.0, 6.0, 241)
    height, width = gray.shape
    for s in np.linspace(40.0, np.linalg.norm(end - start), 80):  # skip the junction region
        centre = start + s * direction
        if not (margin < centre[0] < width - margin and margin < centre[1] < height - margin):
            continue
        profile = bilinear(gray, centre + ts[:, None] * normal)
        middle = (profile[:40].mean() + profile[-40:].mean()) / 2
        crossings = np.flatnonzero(np.diff(np.sign(profile - middle)) != 0)
        k = crossings[np.argmin(np.abs(ts[crossings]))]
        offsets.append(ts[k] + (middle - profile[k]) / (profile[k + 1] - profile[k]) * (ts[1] - ts[0]))
    return np.array(offsets)


def spot_centroid(image: np.ndarray) -> np.ndarray:
    """Centroid (x, y) [px] of the red laser spot, weighted by its redness."""
    rgb = image.astype(float)
    redness = np.clip(rgb[..., 0] - np.maximum(rgb[..., 1], rgb[..., 2]) - 40.0, 0.0, None)
    ys, xs = np.nonzero(redness)
    weights = redness[ys, xs]
    return np.array([xs @ weights, ys @ weights]) / weights.sum()


@pytest.fixture(scope="module")
def scene() -> tuple[vc.Cell, vr.RobotModel]:
    config = vc.CellConfig()
    return vc.make_cell(config), vr.load_robot(config.rig)


VIEWS = [((-1.0, -1.0, -1.0), (0.0, 0.0, 1.0), 0.55), ((-0.8, -1.1, -1.0), (0.2, 0.0, 1.0), 0.5)]


@pytest.mark.parametrize(("view", "up", "distance"), VIEWS)
def test_projected_edges_and_spot_land_on_the_rendered_ones(scene, view, up, distance) -> None:
    """Quality profile: mean |edge offset| ≤ 0.2 px on each seam, spot centroid within 0.3 px of the hit."""
    cell, robot = scene
    vc.set_joint_positions(cell, vr.solve_ik(robot, view_of_part(cell.config, distance, view, up), READY))
    renderer = vc.make_renderer(cell, profile="quality")
    image = renderer.render()
    renderer.close()
    truth, K = vc.ground_truth(cell), vc.camera_intrinsics(cell)
    gray = image.astype(float).mean(axis=2)
    junction = project(K, truth.junction)
    for end in project(K, truth.edge_ends):
        offsets = edge_offsets(gray, junction, end)
        assert len(offsets) >= 20 and np.mean(np.abs(offsets)) <= 0.2, offsets
    assert truth.laser_hit_camera is not None
    spot = spot_centroid(image)
    assert np.linalg.norm(spot - project(K, truth.laser_hit_camera)) <= 0.3


def test_fast_profile_is_faster_and_still_places_the_edges(scene) -> None:
    """Fast profile (no multisampling): same geometry to 0.5 px mean, and faster to render (median of 3)."""
    import time

    cell, robot = scene
    vc.set_joint_positions(cell, vr.solve_ik(robot, vc.default_desired_pose(cell.config), READY))
    timings = {}
    images = {}
    for profile in ("quality", "fast"):
        renderer = vc.make_renderer(cell, profile=profile)
        images[profile] = renderer.render()
        samples = []
        for _ in range(3):
            start = time.perf_counter()
            renderer.render()
            samples.append(time.perf_counter() - start)
        timings[profile] = float(np.median(samples))
        renderer.close()
    K, truth = vc.camera_intrinsics(cell), vc.ground_truth(cell)
    junction = project(K, truth.junction)
    for end in project(K, truth.edge_ends):
        assert np.mean(np.abs(edge_offsets(images["fast"].astype(float).mean(axis=2), junction, end))) <= 0.5
    assert timings["fast"] < timings["quality"], timings


def test_render_larger_than_the_buffer_is_rejected(scene) -> None:
    """An overview render larger than the offscreen buffer raises CellError with the sizes and the fix."""
    cell, _ = scene
    message = r"1024×768 exceeds the offscreen buffer 640×480: .*offscreen=\(1024, 768\)"
    with pytest.raises(vc.CellError, match=message):
        vc.make_renderer(cell, camera="overview", size=(1024, 768))


def test_unknown_camera_and_profile_are_rejected(scene) -> None:
    """Unknown camera or profile names raise CellError listing the valid ones."""
    cell, _ = scene
    with pytest.raises(vc.CellError, match=r"camera must be one of \('eye', 'overview'\), got 'side'"):
        vc.make_renderer(cell, camera="side")
    profiles = r"\('quality', 'fast', 'progressive'\)"
    with pytest.raises(vc.CellError, match=rf"render profile must be one of {profiles}, got 'hd'"):
        vc.make_renderer(cell, profile="hd")  # type: ignore[arg-type]


def test_missing_gl_backend_gives_an_error_naming_the_variable() -> None:
    """Without a usable GL backend (glx, no display) make_renderer raises an error naming MUJOCO_GL."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MUJOCO_GL"] = "glx"
    code = ("from vs_lines import cell as vc\ntry:\n    vc.make_renderer(vc.make_cell())\n"
            "except vc.RenderBackendError as err:\n    print('RenderBackendError:', err)\n")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    result = subprocess.run([sys.executable, "-c", code], check=False, env=env, capture_output=True,
                            text=True, timeout=120, cwd=root)
    assert "RenderBackendError:" in result.stdout and "MUJOCO_GL=glx" in result.stdout
    assert "Use MUJOCO_GL=egl" in result.stdout


def scene_order_render(renderer: vc.CellRenderer, offset: np.ndarray | None = None) -> np.ndarray:
    """The renderer's camera drawn in MuJoCo's own scene order (floor first), its samples shifted by
    ``offset`` (dx, dy) [px] if given."""
    assert renderer.gl is not None
    renderer.renderer.update_scene(renderer.cell.data, camera=renderer.camera)
    if offset is not None:
        shift_samples(renderer.renderer.scene, offset, renderer.renderer.width, renderer.renderer.height)
    return renderer.gl.submit(renderer.renderer.render).result()


@pytest.mark.parametrize("profile", ["fast", "quality"])
def test_planes_drawn_last_give_the_same_image(scene, profile) -> None:
    """Drawing the floor after the part changes no pixel (the depth test decides), in both profiles."""
    cell, robot = scene
    vc.set_joint_positions(cell, vr.solve_ik(robot, vc.default_desired_pose(cell.config), READY))
    renderer = vc.make_renderer(cell, profile=profile)
    image = renderer.render()
    scene_geoms = renderer.renderer.scene.geoms
    types = [scene_geoms[i].type for i in range(renderer.renderer.scene.ngeom)]
    renderer.renderer.update_scene(cell.data, camera=renderer.camera)
    renderer.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = profile == "quality"
    assert renderer.gl is not None
    original = renderer.gl.submit(renderer.renderer.render).result()
    renderer.close()
    assert types[-1] == mujoco.mjtGeom.mjGEOM_PLANE and types[0] != mujoco.mjtGeom.mjGEOM_PLANE
    np.testing.assert_array_equal(image, original)


@pytest.mark.parametrize("offset", [(1.0, 0.0), (0.0, 1.0), (-1.0, 1.0)])
def test_shifting_the_samples_by_a_pixel_shifts_the_image_by_one(scene, offset) -> None:
    """Samples shifted by (dx, dy) = one pixel show, at pixel (x, y), what pixel (x + dx, y + dy) showed (but
    for a few pixels of the shading's interpolation): the sign and scale of the progressive profile's offsets."""
    cell, robot = scene
    vc.set_joint_positions(cell, vr.solve_ik(robot, vc.default_desired_pose(cell.config), READY))
    renderer = vc.make_renderer(cell, profile="fast")
    centred, shifted = scene_order_render(renderer), scene_order_render(renderer, np.array(offset))
    renderer.close()
    dx, dy = int(offset[0]), int(offset[1])
    height, width = centred.shape[:2]
    expected = centred[max(dy, 0):height + min(dy, 0), max(dx, 0):width + min(dx, 0)]
    got = shifted[max(-dy, 0):height + min(-dy, 0), max(-dx, 0):width + min(-dx, 0)]
    differing = np.count_nonzero(np.abs(got.astype(int) - expected).max(axis=2) > 2)
    assert differing < 0.001 * got.shape[0] * got.shape[1], differing


def test_progressive_averages_a_held_view_and_starts_again_when_the_camera_moves(scene) -> None:
    """Frames of a view held still average the samples taken so far (from the 8th on: the still image); a
    camera moved by more than STILL_PX gets its newest render alone."""
    cell, robot = scene
    q = vr.solve_ik(robot, vc.default_desired_pose(cell.config), READY)
    vc.set_joint_positions(cell, q)
    renderer = vc.make_renderer(cell, profile="progressive")
    frames = [renderer.render() for _ in range(len(JITTER) + 2)]
    still = renderer.render_still()
    assert not np.array_equal(frames[0], still)  # one sample: the first offset's render, different on the edges
    for frame in frames[len(JITTER) - 1:]:
        np.testing.assert_array_equal(frame, still)
    vc.set_joint_positions(cell, q + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.01]))  # a turn of many pixels
    moved = renderer.render()
    renderer.close()
    fast = vc.make_renderer(cell, profile="fast")
    np.testing.assert_array_equal(moved, scene_order_render(fast, JITTER[(len(frames) + len(JITTER)) % len(JITTER)]))
    fast.close()


def test_progressive_still_frames_resolve_a_seam_along_a_pixel_column(scene) -> None:
    """The default view's z seam runs along a pixel boundary: one sample per pixel leaves it unknown to ±½ px
    (its offset in the tracked line spreads ≥ 0.1 px over sub-pixel camera turns); the progressive profile's
    held frames give the quality profile's precision (spread ≤ 0.05 px) for the line and the spot."""
    cell, robot = scene
    q0 = vr.solve_ik(robot, vc.default_desired_pose(cell.config), READY)
    T0 = vc.default_desired_pose(cell.config)
    K = vc.camera_intrinsics(cell)
    rng = np.random.default_rng(3)
    poses = []
    for _ in range(10):
        T = T0.copy()
        T[:3, :3] = T0[:3, :3] @ so3_exp(rng.normal(scale=np.radians(0.04), size=3))
        poses.append(vr.solve_ik(robot, T, q0))
    spread = {}
    for profile in ("fast", "progressive"):
        renderer, tracker = vc.make_renderer(cell, profile=profile), Tracker(K)
        offsets, spots = [], []
        for q in poses:
            vc.set_joint_positions(cell, q)
            truth = vc.ground_truth(cell)
            result = tracker.detect(renderer.render_still())
            junction, end = project(K, truth.junction), project(K, truth.edge_ends[2])
            line = result.lines_px[2]
            offsets.append(line[:2] @ (0.5 * (junction + end)) + line[2])
            spots.append(result.spot_px - project(K, truth.laser_hit_camera))
        renderer.close()
        spread[profile] = (np.std(offsets), np.std(spots, axis=0).max())
    assert spread["fast"][0] >= 0.1, spread
    assert spread["progressive"][0] <= 0.05 and spread["progressive"][1] <= 0.05, spread


def test_the_progressive_average_is_the_rounded_mean_of_the_last_eight_frames() -> None:
    """Frame k of a held view is the mean of frames 1 … k rounded to the nearest grey level (halves up), then
    the mean of the last 8; a restart forgets them."""
    rng = np.random.default_rng(0)
    images = [rng.integers(0, 256, (4, 5, 3), dtype=np.uint8) for _ in range(11)]
    accumulator = _Accumulator()
    for k, image in enumerate(images):
        window = np.array(images[max(0, k + 1 - len(JITTER)):k + 1], dtype=float)
        np.testing.assert_array_equal(accumulator.add(image), np.floor(window.mean(axis=0) + 0.5))
    np.testing.assert_array_equal(accumulator.add(images[0], restart=True), images[0])
