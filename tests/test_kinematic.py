"""The ideal-camera simulator: the built-in scenarios converge in the full 6-DoF pose, decoupling, the laser,
the field of view, batching and general line sets."""

from __future__ import annotations

import numpy as np
import pytest

from vs_lines.config.scenario import load_scenario
from vs_lines.control import Gains
from vs_lines.errors import VsLinesError
from vs_lines.geometry import look_at, make_pose, project, so3_exp
from vs_lines.kinematic import IdealCamera, LaserPointer, LineSet, observe, teach
from vs_lines.loop.setups import kinematic_setup
from vs_lines.plants.kinematic_run import KinematicSetup, simulate


@pytest.mark.parametrize("activation", ["sequential", "simultaneous"])
@pytest.mark.parametrize("name", ["translation", "rotation", "complex"])
def test_builtin_scenarios_converge_in_the_full_pose(name, activation):
    """translation, rotation, complex × sequential, simultaneous: pose within 1e-6 m and 1e-6 rad (laser depth)."""
    scenario = load_scenario(name)
    result = simulate(kinematic_setup(scenario, activation=activation), scenario.desired_pose(),
                      scenario.initial_pose(), keep_history=False)
    assert result.status[0] == "converged"
    assert result.translation_error_m[0] < 1e-6
    assert result.rotation_error_rad[0] < 1e-6
    assert result.steps[0] < scenario.values["run"]["max_steps"]


def test_pure_translation_never_rotates():
    """Partial decoupling: the translation scenario commands ω ≡ 0 (to 1e-12) all along."""
    scenario = load_scenario("translation")
    result = simulate(kinematic_setup(scenario), scenario.desired_pose(), scenario.initial_pose())
    assert result.status[0] == "converged"
    assert np.abs(result.history.screw[..., 3:]).max() <= 1e-12


def test_depth_phase_moves_the_camera_on_a_straight_line():
    """§4.5: once the partial pose is reached, depth control moves the camera along the line of sight only."""
    scenario = load_scenario("rotation")
    desired = scenario.desired_pose()
    initial = desired @ make_pose(np.eye(3), [0.0, 0.0, 0.08])  # right partial pose, 8 cm too far
    result = simulate(kinematic_setup(scenario), desired, initial)
    positions = result.history.T_part_camera[:, 0, :3, 3]
    axis = (positions[-1] - positions[0]) / np.linalg.norm(positions[-1] - positions[0])
    offsets = positions - positions[0]
    deviation = np.linalg.norm(offsets - np.outer(offsets @ axis, axis), axis=1)
    assert result.status[0] == "converged"
    assert deviation.max() < 1e-9
    assert np.abs(result.history.h - result.history.h[0]).max() < 1e-9  # the image lines never move


def test_laser_spot_moves_on_the_learned_line_and_k_matches_it():
    """Remark 3: spots from any pose lie on the learned line; k has the sign and size of ds/dx at the pose."""
    scenario = load_scenario("complex")
    setup = kinematic_setup(scenario)
    T_star = scenario.desired_pose()
    taught = teach(T_star, setup.lines, setup.camera, setup.laser)
    assert taught.desired.laser == pytest.approx(0.0, abs=1e-9)
    poses = T_star @ np.stack([make_pose(so3_exp(np.array([0.02 * i, -0.01 * i, 0.0])), [0.01 * i, 0.0, 0.03 * i])
                               for i in range(-3, 4)])
    spots = observe(poses, setup.lines, setup.camera, setup.laser, taught.laser_line).spot_px
    assert np.abs(taught.laser_line.residual(spots)).max() < 1e-9
    u_l = taught.desired.junction
    step = 1e-5  # the scene moves by +step along u_l when the camera moves by −step
    s_near = observe(T_star @ make_pose(np.eye(3), -step * u_l), setup.lines, setup.camera, setup.laser,
                     taught.laser_line).features.laser
    assert s_near / step == pytest.approx(taught.k, rel=1e-2)


def test_laser_spot_is_where_the_beam_meets_a_plate():
    """The ideal spot is on a plate of the trihedron and on the beam, and it projects to the reported pixel."""
    scenario = load_scenario("translation")
    setup = kinematic_setup(scenario)
    T = scenario.desired_pose()
    spot = setup.laser.cast(T, setup.lines.faces)
    assert np.isclose(spot, 0.0, atol=1e-12).any()  # on one of the planes x = 0, y = 0 or z = 0
    beam_origin = T[:3, :3] @ setup.laser.origin + T[:3, 3]
    beam = T[:3, :3] @ setup.laser.direction
    assert np.linalg.norm(np.cross(spot - beam_origin, beam)) < 1e-12
    spot_camera = T[:3, :3].T @ (spot - T[:3, 3])
    pixel = observe(T, setup.lines, setup.camera, setup.laser, None).spot_px
    assert np.allclose(pixel, project(setup.camera.K, spot_camera))


def test_lines_leaving_the_image_stop_the_run():
    """With image borders on, a start that loses the trihedron ends as lost_features; unbounded, it converges."""
    scenario = load_scenario("translation")
    desired = scenario.desired_pose()
    initial = desired @ make_pose(so3_exp(np.array([0.0, 0.9, 0.0])), [0.0, 0.0, 0.0])  # look 52° aside
    bounded = simulate(kinematic_setup(scenario), desired, initial, keep_history=False)
    assert bounded.status[0] == "lost_features" and bounded.steps[0] == 0 and bounded.lines_lost[0] >= 1
    unbounded_setup = KinematicSetup(camera=IdealCamera(unbounded=True))
    assert simulate(unbounded_setup, desired, initial, keep_history=False).status[0] == "converged"


def test_step_budget_is_reported():
    """A run out of steps ends as max_steps after exactly that many steps."""
    scenario = load_scenario("complex")
    result = simulate(kinematic_setup(scenario, max_steps=7), scenario.desired_pose(), scenario.initial_pose())
    assert result.status[0] == "max_steps" and result.steps[0] == 7
    assert len(result.history.time) == 8


def test_batch_equals_single_runs(rng):
    """A batch of B runs gives the same statuses, steps and final errors as B separate runs."""
    scenario = load_scenario("complex")
    setup = kinematic_setup(scenario, max_steps=3000)
    desired = scenario.desired_pose()
    initial = np.stack([desired @ make_pose(so3_exp(rng.normal(scale=0.3, size=3)), rng.normal(scale=0.05, size=3))
                        for _ in range(4)])
    batch = simulate(setup, desired, initial, keep_history=False)
    for i in range(4):
        alone = simulate(setup, desired, initial[i], keep_history=False)
        assert alone.status[0] == batch.status[i] and alone.steps[0] == batch.steps[i]
        assert alone.translation_error_m[0] == pytest.approx(batch.translation_error_m[i], abs=1e-12)


def test_general_line_sets_converge_with_the_depth_weighted_law(rng):
    """n = 4 skew lines (a warped window frame, no junction), eq (43) + eq (47) with the desired depths: every
    u_i and h_i reaches its desired value, and with 4 non-concurrent lines so does the full pose."""
    starts = np.array([[-0.3, -0.2, 0.0], [0.2, -0.3, 0.0], [0.3, 0.2, 0.1], [-0.2, 0.3, -0.1]])
    ends = np.array([[0.3, -0.2, 0.0], [0.2, 0.3, 0.0], [-0.3, 0.2, 0.1], [-0.2, -0.3, -0.1]])
    setup = KinematicSetup(lines=LineSet(starts=starts, ends=ends), laser=None, translation_law="depth_weighted",
                           max_steps=4000, gains=Gains(mu_u=1.0, mu_h=2.0))
    desired = look_at([0.1, -0.1, 0.9], [-0.1, 0.1, -0.9], [0, 1, 0])
    initial = np.stack([desired @ make_pose(so3_exp(rng.normal(scale=0.2, size=3)), rng.normal(scale=0.08, size=3))
                        for _ in range(12)])
    in_view = observe(initial, setup.lines, setup.camera, LaserPointer(), None).in_view
    result = simulate(setup, desired, initial[in_view], keep_history=False)
    assert in_view.sum() >= 8
    assert np.all(result.status == "converged")
    assert np.all(result.translation_error_m < 1e-6) and np.all(result.rotation_error_rad < 1e-6)


def test_teaching_fails_clearly_when_the_laser_misses():
    """A laser aimed away from the part gives a clear error at teaching time, not a silent NaN."""
    scenario = load_scenario("translation")
    setup = kinematic_setup(scenario)
    with pytest.raises(VsLinesError, match="laser spot misses"):
        teach(scenario.desired_pose(), setup.lines, setup.camera, LaserPointer(direction=np.array([1.0, 0.0, 0.05])))
