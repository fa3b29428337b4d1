"""§4.4: edge directions from one image, the in-octant test the paper leaves implicit, and the ambiguous
(−, −, −) octant where a concave and a convex corner give the same image."""

import itertools

import numpy as np
import pytest

from vs_lines.geometry.orientation import (
    INSIDE_OCTANT,
    OCTANT_MARGIN,
    OPPOSITE_OCTANT,
    edge_orientations,
    handedness,
    image_angle_cosines,
    inside_octant,
    mirrored_view,
)
from vs_lines.geometry.se3 import look_at
from vs_lines.kinematic import IdealCamera, observe, orthogonal_trihedron
from vs_lines.kinematic.sensors import LaserPointer
from vs_lines.loop.setups import kinematic_setup

LINES, CAMERA, LASER = orthogonal_trihedron(), IdealCamera(unbounded=True), LaserPointer()


def _view(eye, rng):
    T = look_at(eye, -eye, np.array([0.0, 0.0, 1.0]) + rng.normal(scale=0.3, size=3))
    return observe(T, LINES, CAMERA, LASER, None).features


def test_views_from_inside_the_octant_give_the_true_directions(rng):
    for _ in range(300):
        f = _view(rng.uniform(0.05, 1.0, 3), rng)
        assert inside_octant(f.h, f.junction)
        np.testing.assert_allclose(edge_orientations(f.h, f.junction), f.u, atol=1e-9)


def test_views_from_other_octants_are_refused_not_answered_wrongly(rng):
    """Where the paper is silent: from an octant with one or two negative coordinates the image has an angle
    under 90°; with d₁₂ d₁₃ d₂₃ < 0 (two angles under 90°) the formulas still give unit orthogonal — wrong —
    directions. They are NaN now. (The opposite octant, all coordinates negative, has the same image angles:
    see the octant tests below.)"""
    wrong_before = refused = checked = 0
    for _ in range(600):
        eye = rng.uniform(0.1, 1.0, 3) * np.where(rng.uniform(size=3) < 0.5, -1.0, 1.0)
        if (eye > 0).all() or (eye < 0).all():
            continue
        f = _view(eye, rng)
        c = image_angle_cosines(f.h, f.junction)
        if np.min(np.abs(c)) < OCTANT_MARGIN:  # on the octant's boundary to within noise
            continue
        if np.prod(c) < 0:  # what the cos² test alone would have let through
            wrong_before += 1
        checked += 1
        refused += bool(np.isnan(edge_orientations(f.h, f.junction)).all())
        assert not inside_octant(f.h, f.junction)
    assert refused == checked > 300 and wrong_before > 50


def test_the_cell_says_why_section_4_4_gave_no_directions(rng):
    """A lost run's message names the octant when that is the reason, the singular view otherwise."""
    from vs_lines.plants.cell_plant import _orientation_failure
    from vs_lines.vision.result import Status, VisionResult

    def result(eye):
        f = _view(eye, rng)
        return VisionResult(Status.TRACKED, "", (), f, np.zeros((3, 3)), np.zeros(2), np.zeros(2), np.zeros(3))

    assert "outside the trihedron's octant" in _orientation_failure(result(np.array([0.5, -0.4, 0.6])))
    assert "plate's plane" in _orientation_failure(result(np.array([0.5, 0.4, 0.6])))
    assert "plate's plane" in _orientation_failure(None)


#: The two corner types and the octant each is taught from, with its §4.4 sign: the concave corner (the cell's:
#: the camera inside the plates' octant, edges towards it) and the same edges seen from behind the plates, where
#: they form a convex corner (edges away from the camera).
CORNERS = {"concave": (np.ones(3), INSIDE_OCTANT), "convex": (-np.ones(3), OPPOSITE_OCTANT)}
OCTANTS = list(itertools.product((1.0, -1.0), repeat=3))


def _reflected(u, junction):
    """u (..., 3, 3) reflected through the plane ⊥ the view line: the other reading of the same image."""
    u_l = junction / np.linalg.norm(junction)
    return u - 2.0 * (u @ u_l)[..., None] * u_l


@pytest.mark.parametrize("corner", list(CORNERS))
@pytest.mark.parametrize("octant", OCTANTS, ids=lambda o: "".join("+" if c > 0 else "-" for c in o))
def test_each_octant_of_each_corner_type_is_read_refused_as_ambiguous_or_refused_as_outside(corner, octant, rng):
    """Taught from its own octant with its sign ε, each corner type is read exactly from that octant; from the
    opposite octant the image angles are the same, the reading is the mirror image of the true edges (opposite
    handedness) and :func:`mirrored_view` flags it (the loop's ``ambiguous_view``); from the six mixed octants
    it is NaN (``lost_features``, outside the octant)."""
    own, epsilon = CORNERS[corner]
    taught = _view(own * 0.35, rng)
    u_taught = edge_orientations(taught.h, taught.junction, epsilon)
    np.testing.assert_allclose(u_taught, taught.u, atol=1e-9)
    octant = np.array(octant)
    checked = 0
    for _ in range(40):
        f = _view(rng.uniform(0.1, 1.0, 3) * octant, rng)
        if np.min(np.abs(image_angle_cosines(f.h, f.junction))) < OCTANT_MARGIN:
            continue  # on an octant boundary to within noise
        checked += 1
        u = edge_orientations(f.h, f.junction, epsilon)
        if np.array_equal(octant, own):
            np.testing.assert_allclose(u, f.u, atol=1e-9)
            assert not mirrored_view(u, u_taught)
        elif np.array_equal(octant, -own):
            assert inside_octant(f.h, f.junction)  # the same image angles as from the corner's own octant
            np.testing.assert_allclose(u, _reflected(f.u, f.junction), atol=1e-9)
            assert handedness(u) == -handedness(f.u) and mirrored_view(u, u_taught)
        else:
            assert np.isnan(u).all() and not mirrored_view(u, u_taught)
    assert checked >= 20


def test_the_loop_stops_the_mirrored_reading_as_ambiguous_view():
    """Measured from pixels (§4.4 with the taught ε), a camera in the opposite octant ends ``ambiguous_view`` at
    its first cycle without moving, and a start in the taught octant still converges."""
    import dataclasses

    from vs_lines.config.scenario import load_scenario
    from vs_lines.geometry.se3 import make_pose
    from vs_lines.kinematic.perturb import Perturbation
    from vs_lines.plants.kinematic_run import simulate

    scenario = load_scenario("complex")
    setup = kinematic_setup(scenario, max_steps=3000)
    setup = dataclasses.replace(setup, perturbation=Perturbation(pixel_noise_px=1e-6),
                                camera=dataclasses.replace(setup.camera, unbounded=True))
    desired = scenario.desired_pose()
    behind = look_at(-desired[:3, 3], desired[:3, 3], np.array([0.0, 0.0, 1.0]))  # the mirror point, at the junction
    near = desired @ make_pose(np.eye(3), np.array([0.02, -0.01, 0.03]))
    result = simulate(setup, desired, np.stack([behind, near]), keep_history=False)
    assert list(result.status) == ["ambiguous_view", "converged"]
    assert result.steps[0] == 0 and "mirror image" in result.message[0]
