"""Accuracy of the vision pipeline against the cell's ground truth: 50 random IK views (detection) and smooth
image sequences (tracking), including the complex scenario's start close to a plate's plane."""

from __future__ import annotations

import numpy as np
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
from vs_lines.vision import DEFAULT_SHADES, PlateShades, Status, Tracker, VisionResult


def errors(result: VisionResult, truth: Truth) -> dict[str, np.ndarray]:
    """Per-line h and u errors [deg], line distances [px], spot error [px] and identity (h_i · h_i* > 0.9)."""
    return {"h": angle_deg(result.features.h, truth.features.h), "u": angle_deg(result.features.u, truth.features.u),
            "line": line_distance_px(result.lines_px, truth),
            "spot": np.atleast_1d(np.linalg.norm(result.spot_px - truth.spot_px)),
            "same": np.einsum("ij,ij->i", result.features.h, truth.features.h) > 0.9}


def medians(records: list[dict[str, np.ndarray]]) -> dict[str, float]:
    return {key: float(np.median(np.concatenate([r[key] for r in records]))) for key in ("h", "u", "line", "spot")}


def test_detection_over_50_random_views_meets_the_accuracy_targets(scene) -> None:
    """50 seeded IK views, each detected from scratch: medians h ≤ 0.01°, line ≤ 0.05 px, u ≤ 0.05°, spot
    ≤ 0.1 px, and every edge identified (x, y, z, outward) in every view."""
    records = []
    for q in random_configurations(scene, np.random.default_rng(11), 50):
        image, truth = render(scene, q)
        result = Tracker(scene.K).track(image)
        assert result.status is Status.DETECTED, result.message
        records.append(errors(result, truth))
    assert all(r["same"].all() for r in records)
    m = medians(records)
    assert m["h"] <= 0.01 and m["line"] <= 0.05 and m["u"] <= 0.05 and m["spot"] <= 0.1, m


def test_tracking_smooth_sequences_keeps_identities_and_accuracy(scene) -> None:
    """Three smooth 12-frame joint paths between random views: tracked (not re-detected) after the first
    frame, no identity swap, and the same median targets as detection."""
    configurations = random_configurations(scene, np.random.default_rng(12), 4)
    records, statuses = [], []
    for q0, q1 in zip(configurations[:-1], configurations[1:], strict=True):
        tracker = Tracker(scene.K)
        for q in smooth_path(q0, q0 + 0.25 * (q1 - q0), 12):
            image, truth = render(scene, q)
            result = tracker.track(image)
            statuses.append(result.status)
            records.append(errors(result, truth))
    assert statuses.count(Status.TRACKED) == len(statuses) - 3, statuses
    assert all(r["same"].all() for r in records)
    m = medians(records)
    assert m["h"] <= 0.01 and m["line"] <= 0.05 and m["u"] <= 0.05 and m["spot"] <= 0.1, m


def test_complex_scenario_start_near_a_plates_plane_is_tracked_without_swap(scene) -> None:
    """From the complex scenario's initial pose (two edges nearly collinear) towards the taught pose: detected
    at once, then tracked every frame with no identity swap; h within 0.3° on every line of every frame and
    within 0.05° in median (one edge is short and low-contrast there)."""
    desired = vc.view_of_part(scene.cell.config, 0.6)
    initial = desired @ make_pose(so3_exp(np.array([-0.04, 0.86, 1.10])), np.array([-0.44, -0.18, -0.15]))
    q0, q1 = vr.solve_ik(scene.robot, initial, READY_Q), vr.solve_ik(scene.robot, desired, READY_Q)
    tracker, h = Tracker(scene.K), []
    for k, q in enumerate(smooth_path(q0, q1, 60)[:20]):
        image, truth = render(scene, q)
        result = tracker.track(image)
        assert result.status is (Status.DETECTED if k == 0 else Status.TRACKED), (k, result.message)
        assert errors(result, truth)["same"].all()
        h.append(angle_deg(result.features.h, truth.features.h))
    assert np.max(h) < 0.3 and np.median(h) < 0.05, np.max(h, axis=1)


def test_shades_taught_at_the_desired_view_fix_the_identities_elsewhere(scene) -> None:
    """Teaching at the desired view gives shades close to the defaults; a tracker using only the taught
    shades identifies x, y, z correctly in 8 other views; a cyclically shifted reference shifts them all."""
    image, _ = render(scene, vr.solve_ik(scene.robot, vc.view_of_part(scene.cell.config), READY_Q))
    teacher = Tracker(scene.K)
    taught = teacher.teach(image, teacher.track(image))
    assert np.max(np.abs(taught.rgb - DEFAULT_SHADES.rgb)) < 25.0
    shifted = PlateShades(taught.rgb[[1, 2, 0]])
    for q in random_configurations(scene, np.random.default_rng(13), 8):
        image, truth = render(scene, q)
        result = Tracker(scene.K, shades=taught).track(image)
        assert result.ok and errors(result, truth)["same"].all()
        other = Tracker(scene.K, shades=shifted).track(image)
        assert other.ok and np.allclose(other.lines_px, result.lines_px[[1, 2, 0]])
