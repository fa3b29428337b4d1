"""Learning the laser's image line from spots seen while moving (§4.2, Remark 3) in the rendered cell, and the
laser coordinate s the pipeline then reports."""

from __future__ import annotations

import numpy as np
import pytest
from test_vision_scenes import make_scene, random_configurations, render

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.spot_marker import spot_rings
from vs_lines.config.scenario import load_scenario
from vs_lines.loop.setups import cell_config, cell_loop
from vs_lines.model.arm import READY_Q
from vs_lines.plants import cell_run
from vs_lines.vision import LaserLineLearner, Tracker
from vs_lines.vision.spot import Spot, skip_radius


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


def test_the_spot_rings_draw_a_gaussian_beam_out_to_the_spot_radius() -> None:
    """Ring j of n is at level j/n out to where exp(−2 r²/w²) = (j − ½)/n: radii fall, levels rise to 1, the
    outer ring is the configured radius."""
    radii, levels = spot_rings(0.008, 16)
    assert radii[0] == 0.008 and np.all(np.diff(radii) < 0) and np.all(np.diff(levels) > 0) and levels[-1] == 1
    w = radii[0] / np.sqrt(-np.log(0.5 / 16) / 2)  # the 1/e² radius
    np.testing.assert_allclose(np.exp(-2 * radii**2 / w**2), (np.arange(1, 17) - 0.5) / 16)


def test_the_spot_is_measured_as_the_camera_moves_along_the_junctions_view_line() -> None:
    """At `complex`'s taught pose (default render), 21 camera positions 50 µm apart along u_l move the true
    spot by 0.004 px each: the measured laser coordinate follows the true one to within 0.005 px RMS about a
    line (a hard-edged marker stood still over 0.3 mm here and then jumped, 0.009 px RMS), and it is never the
    same at two positions 0.2 mm apart. 21 positions 0.6 mm apart take the spot across a whole pixel, every
    sub-pixel phase of the render's 8 samples a pixel: there the error the phase leaves (measured: 0.0051 px
    RMS, 0.011 px at most) is held under 0.007 px RMS."""
    scenario = load_scenario("complex")
    loop = cell_loop(scenario)
    config = cell_config(scenario)
    session = cell_run.open_session(config, loop.profile, loop.imaging, render_ahead=loop.render_ahead)
    try:
        T_desired = config.part.T_world_part @ scenario.desired_pose()
        taught = cell_run.teach(session, T_desired)
        truth = vc.ground_truth(session.cell)
        u_l = truth.junction / np.linalg.norm(truth.junction)
        K, line = session.tracker.K, taught.laser_line
        scans = []
        for half_range in (0.5e-3, 6e-3):
            rows = []
            for step in np.linspace(-half_range, half_range, 21):
                T = T_desired.copy()
                T[:3, 3] += T_desired[:3, :3] @ (step * u_l)
                cell_run.go_to(session, T, taught.q)
                _, seen = cell_run.measure(session)
                hit = K @ vc.ground_truth(session.cell).laser_hit_camera
                rows.append((line.coordinate(seen.spot_px[None])[0], line.coordinate((hit[:2] / hit[2])[None])[0]))
            scans.append(np.array(rows).T)
    finally:
        session.camera.close()
    for (measured, true), bound in zip(scans, (0.005, 0.007), strict=True):
        residual = measured - np.polyval(np.polyfit(true, measured, 1), true)
        assert np.sqrt(np.mean(residual**2)) < bound, residual
    fine, wide = scans
    assert np.all(np.abs(fine[0][4:] - fine[0][:-4]) > 0), fine[0]
    assert np.ptp(wide[1]) > 1.0, wide[1]  # the wide scan crosses a whole pixel


def test_the_edge_search_keeps_off_a_large_spot_by_its_size() -> None:
    """A spot whose core covers π·10² px is kept off by its radius, its 3 px rim and the search profile's reach
    (20 px); one that fits inside the configured least distance by that (9 px for a 5 px core, the seam
    tracker's 45 px for the 10 px one)."""
    assert skip_radius(Spot(np.zeros(2), int(round(np.pi * 100))), 9.0, 7) == pytest.approx(20.0, abs=0.01)
    assert skip_radius(Spot(np.zeros(2), int(round(np.pi * 25))), 9.0, 7) == 9.0
    assert skip_radius(Spot(np.zeros(2), int(round(np.pi * 100))), 45.0, 7) == 45.0
