"""Robustness: Gaussian noise and illumination changes still track; black, saturated, trihedron-free and
two-edge images give a status that names what is missing, never an exception."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from test_vision_scenes import (
    Truth,
    angle_deg,
    line_distance_px,
    random_configurations,
    render,
    smooth_path,
)

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.geometry import make_pose, so3_exp
from vs_lines.model.arm import READY_Q
from vs_lines.vision import Status, Tracker


def degrade(image: np.ndarray, sigma: float, gain: float, rng: np.random.Generator) -> np.ndarray:
    """``image`` × ``gain`` plus Gaussian noise of ``sigma`` grey levels, rounded and clipped to uint8."""
    noisy = image.astype(np.float64) * gain + rng.normal(scale=sigma, size=image.shape)
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)


def hide_edge(image: np.ndarray, truth: Truth, edge: int) -> np.ndarray:
    """``image`` with the plate between edge ``edge`` and edge ``edge`` − 1 painted in the shade of the plate
    across edge ``edge``, so that this edge disappears (as if both faces had the same shade) while the other
    two keep the sign of their grey step."""
    j, ends = truth.junction_px, truth.ends_px
    previous, following = (edge + 2) % 3, (edge + 1) % 3
    corner = ends[edge] + ends[previous] - j  # far corner (the plate's image is nearly a parallelogram)
    unit = (ends - j) / np.linalg.norm(ends - j, axis=1)[:, None]
    across = np.rint(j + 30.0 * (unit[edge] + unit[following])).astype(int)
    colour = image[across[1], across[0]].tolist()
    painted = image.copy()
    cv2.fillPoly(painted, [np.rint(np.array([j, ends[edge], corner, ends[previous]])).astype(np.int32)], colour)
    cv2.line(painted, tuple(np.rint(j).astype(int)), tuple(np.rint(ends[edge]).astype(int)), colour, 5)
    return painted


@pytest.mark.parametrize(("sigma", "gain"), [(2.0, 1.0), (5.0, 1.0), (0.0, 0.8), (0.0, 1.2), (5.0, 1.2)])
def test_noise_and_illumination_still_track_with_bounded_error(scene, sigma, gain) -> None:
    """σ ∈ {2, 5} grey levels and ±20 % illumination over a 10-frame sequence: every frame measured, no
    swap, medians h ≤ 0.03°, line ≤ 0.1 px, u ≤ 0.1°, spot ≤ 0.2 px."""
    rng = np.random.default_rng(21)
    q0, q1 = random_configurations(scene, np.random.default_rng(22), 2)
    tracker, h, u, line, spot = Tracker(scene.K), [], [], [], []
    for q in smooth_path(q0, q0 + 0.2 * (q1 - q0), 10):
        image, truth = render(scene, q)
        result = tracker.track(degrade(image, sigma, gain, rng))
        assert result.ok, result.message
        assert np.all(np.einsum("ij,ij->i", result.features.h, truth.features.h) > 0.9)
        h.append(angle_deg(result.features.h, truth.features.h))
        u.append(angle_deg(result.features.u, truth.features.u))
        line.append(line_distance_px(result.lines_px, truth))
        spot.append(np.linalg.norm(result.spot_px - truth.spot_px))
    m = [float(np.median(values)) for values in (h, u, line, spot)]
    assert m[0] <= 0.03 and m[1] <= 0.1 and m[2] <= 0.1 and m[3] <= 0.2, m


@pytest.mark.parametrize(("value", "what"), [(0, "black image"), (255, "saturated image"), (128, "no contrast")])
def test_black_saturated_and_flat_images_say_so(scene, value, what) -> None:
    """Uniform images (also after tracking) return BAD_IMAGE naming the problem, with NaN features."""
    image, _ = render(scene, vr.solve_ik(scene.robot, vc.view_of_part(scene.cell.config), READY_Q))
    tracker = Tracker(scene.K)
    assert tracker.track(image).ok
    result = tracker.track(np.full_like(image, value))
    assert result.status is Status.BAD_IMAGE and what in result.message
    assert "trihedron" in result.missing and np.all(np.isnan(result.features.h))


def test_a_view_without_the_trihedron_reports_no_trihedron(scene) -> None:
    """The camera tilted 70° up from the taught view (floor plate and cell, no junction): NO_TRIHEDRON."""
    T = vc.view_of_part(scene.cell.config) @ make_pose(so3_exp(np.array([-1.2, 0.0, 0.0])), np.zeros(3))
    image, _ = render(scene, vr.solve_ik(scene.robot, T, READY_Q))
    result = Tracker(scene.K).track(image)
    assert result.status is Status.NO_TRIHEDRON and "trihedron" in result.missing
    assert not result.ok and np.all(np.isnan(result.features.u))


def test_a_hidden_edge_is_reported_by_name_while_tracking_and_as_two_edges_when_detecting(scene) -> None:
    """Edge x painted over: a tracker reports PARTIAL with 'edge x' missing (no jump to another edge); a fresh
    detection reports PARTIAL with only 2 edges at the junction."""
    image, truth = render(scene, vr.solve_ik(scene.robot, vc.view_of_part(scene.cell.config), READY_Q))
    painted = hide_edge(image, truth, 0)
    tracker = Tracker(scene.K)
    assert tracker.track(image).ok
    result = tracker.track(painted)
    assert result.status is Status.PARTIAL and result.missing == ("edge x",), result.message
    fresh = Tracker(scene.K).track(painted)
    assert fresh.status is Status.PARTIAL and "only 2 edges" in fresh.message, fresh.message
    assert tracker.track(image).status is Status.DETECTED  # re-detected once the edge is back


def test_a_missing_laser_spot_keeps_the_lines_and_names_the_spot(scene) -> None:
    """The spot painted out: lines still measured, 'laser spot' missing, s is NaN."""
    image, truth = render(scene, vr.solve_ik(scene.robot, vc.view_of_part(scene.cell.config), READY_Q))
    x, y = np.rint(truth.spot_px).astype(int)
    image[y - 8:y + 9, x - 8:x + 9] = image[y - 12, x - 12]
    result = Tracker(scene.K).track(image)
    assert result.ok and result.missing == ("laser spot",) and np.isnan(result.features.laser)
    assert np.all(np.isnan(result.spot_px)) and np.all(np.isfinite(result.features.u))


def test_motion_beyond_the_search_range_is_tracked_from_the_second_frame(scene) -> None:
    """A junction moving 16-18 px a frame, more than twice the edges' ±7 px search: the first two frames are
    detections, and from the third the constant-velocity prediction from those two (a detection's rays count as
    the last frame's) keeps it tracked, as accurately. (With a detection's rays not counted, every frame was a
    detection: the first frames of a servo that starts fast, where re-detection can fail on the plates' shades.)"""
    q0, = random_configurations(scene, np.random.default_rng(31), 1)
    step = np.zeros(6)
    step[4] = 0.03  # [rad] a frame, on the wrist: the image moves almost rigidly
    tracker, statuses, junctions, errors = Tracker(scene.K), [], [], []
    for k in range(8):
        image, truth = render(scene, q0 + k * step)
        result = tracker.track(image)
        assert result.ok, result.message
        statuses.append(result.status)
        junctions.append(truth.junction_px)
        errors.append(line_distance_px(result.lines_px, truth).max())
    motion = np.linalg.norm(np.diff(junctions, axis=0), axis=1)
    assert motion.min() > 2 * tracker.config.edges.search_px, motion
    assert statuses[:2] == [Status.DETECTED] * 2 and statuses[2:] == [Status.TRACKED] * 6, statuses
    assert max(errors) < 0.1, errors


def test_a_stop_after_fast_motion_is_tracked_where_last_seen(scene) -> None:
    """The arm stops after moving 16-18 px a frame: the constant-velocity prediction overshoots by a frame's
    motion, beyond the search, and the tracker looks where the edges were last seen instead of detecting."""
    q0, = random_configurations(scene, np.random.default_rng(31), 1)
    step = np.zeros(6)
    step[4] = 0.03  # [rad] a frame
    tracker = Tracker(scene.K)
    statuses = [tracker.track(render(scene, q0 + min(k, 4) * step)[0]).status for k in range(8)]  # still from 4
    assert statuses[2:] == [Status.TRACKED] * 6, statuses
