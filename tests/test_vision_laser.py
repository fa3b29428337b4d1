"""Learning the laser's image line from spots seen while moving (§4.2, Remark 3) in the rendered cell, and the
laser coordinate s the pipeline then reports."""

from __future__ import annotations

import numpy as np
from test_vision_scenes import make_scene, random_configurations, render

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.arm import READY_Q
from vs_lines.vision import LaserLineLearner, Tracker


def test_spots_seen_while_moving_give_a_line_that_every_later_spot_lies_on() -> None:
    """Spots tracked at 6 distances along the taught view line give the laser line; the spots of 10 random
    views (other targets) lie within 0.3 px of it, s is within 0.15 px of the true spot's s, and s grows as
    the camera nears the part (monotonic)."""
    scene = make_scene()
    tracker, learner, seen = Tracker(scene.K), LaserLineLearner(), []
    for distance in np.linspace(0.75, 0.4, 6):
        T = vc.view_of_part(scene.cell.config, distance)
        image, _ = render(scene, vr.solve_ik(scene.robot, T, READY_Q))
        result = tracker.track(image)
        assert result.ok and not result.missing, result.message
        learner.add(result.spot_px)
        seen.append(result.spot_px)
    line = learner.fit(origin_px=seen[-1])
    tracker.laser_line = line
    assert np.all(np.diff(line.coordinate(np.array(seen))) > 0)
    residuals, s_errors = [], []
    for q in random_configurations(scene, np.random.default_rng(31), 10):
        image, truth = render(scene, q)
        result = tracker.track(image)
        assert result.ok and np.isfinite(result.features.laser), result.message
        residuals.append(line.residual(result.spot_px))
        s_errors.append(result.features.laser - line.coordinate(truth.spot_px))
    scene.renderer.close()
    assert np.max(np.abs(residuals)) < 0.3 and np.max(np.abs(s_errors)) < 0.15, (residuals, s_errors)
