"""The noise floor's frames: turns about the optical centre whose true features are known without depth."""

import numpy as np

from vs_lines.config.scenario import load_scenario
from vs_lines.geometry.features import feature_errors, turned_features
from vs_lines.geometry.se3 import so3_log
from vs_lines.kinematic.observe import observe
from vs_lines.kinematic.teach import DITHER_FRAMES, DITHER_PX, dither_rotations, teaching_poses
from vs_lines.loop.floor import teaching_floor
from vs_lines.loop.setups import kinematic_setup


def _taught():
    scenario = load_scenario("complex")
    setup = kinematic_setup(scenario)
    T = scenario.desired_pose()
    return setup, T, observe(T, setup.lines, setup.camera, setup.laser, None)


def test_turned_features_are_what_a_turned_camera_observes():
    """eqs (20)–(21) with v = 0 integrated exactly: u̲, h̲ and u̲_l of the turned camera are Rᵀ times the taught."""
    setup, T, taught = _taught()
    around = teaching_poses(T, taught.features.junction, float(setup.camera.K[1, 1]))
    seen = observe(around.turned, setup.lines, setup.camera, setup.laser, None).features
    expected = turned_features(taught.features, around.rotations)
    errors = feature_errors(seen, expected)
    assert np.max(errors.orientation) < 1e-12 and np.max(errors.image) < 1e-12
    assert np.max(np.linalg.norm(seen.junction - expected.junction, axis=-1)) < 1e-12
    assert np.isnan(expected.laser).all()  # the spot moves with the beam: not predicted
    untouched = feature_errors(seen, taught.features)  # while the taught features themselves are resolved away
    assert np.min(untouched.image) > 1e-5


def test_dither_turns_move_the_image_by_a_fraction_of_a_pixel_about_every_axis():
    focal = 554.3
    rotations = dither_rotations(focal)
    vectors = so3_log(rotations)
    motion_px = np.linalg.norm(vectors, axis=-1) * focal
    assert len(rotations) == DITHER_FRAMES
    assert DITHER_PX[0] <= motion_px.min() and motion_px.max() <= DITHER_PX[1]
    axes = vectors / np.linalg.norm(vectors, axis=-1, keepdims=True)
    assert np.linalg.norm(axes.mean(0)) < 0.1  # spread over the sphere, not one direction
    assert np.linalg.eigvalsh(axes.T @ axes / len(axes)).min() > 0.25
    np.testing.assert_array_equal(rotations, dither_rotations(focal))  # deterministic


def test_teaching_floor_measures_each_frame_against_what_it_should_see():
    """A frame measured with an error e adds e to the floor whichever kind it is; exact frames add nothing."""
    setup, T, taught = _taught()
    f = taught.features
    around = teaching_poses(T, f.junction, float(setup.camera.K[1, 1]), still_frames=4)
    one = type(f)(f.h, f.u, f.junction, 0.0)
    stack = lambda n: type(f)(np.broadcast_to(f.h, (n, 3, 3)), np.broadcast_to(f.u, (n, 3, 3)),  # noqa: E731
                              np.broadcast_to(f.junction, (n, 3)), np.zeros(n))
    turned = turned_features(f, around.rotations)
    exact = teaching_floor(stack(4), stack(9), turned, around.rotations, one, np.zeros(9))
    assert exact.orientation < 1e-12 and exact.image < 1e-12 and exact.frames == 4 + 9 + DITHER_FRAMES
    tilted = np.array(turned.u)
    tilted[:, 0] = np.cos(1e-3) * tilted[:, 0] + np.sin(1e-3) * np.cross(tilted[:, 0], tilted[:, 1])
    noisy = teaching_floor(stack(4), stack(9), type(f)(turned.h, tilted, turned.junction, turned.laser),
                           around.rotations, one, np.zeros(9))
    assert noisy.orientation > 0.9e-3 and noisy.image < 1e-12  # the turned frames' error is seen
