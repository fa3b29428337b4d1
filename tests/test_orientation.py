"""§4.4: edge directions from one image, and the in-octant test the paper leaves implicit."""

import numpy as np

from vs_lines.geometry.orientation import OCTANT_MARGIN, edge_orientations, image_angle_cosines, inside_octant
from vs_lines.geometry.se3 import look_at
from vs_lines.kinematic import IdealCamera, observe, orthogonal_trihedron
from vs_lines.kinematic.sensors import LaserPointer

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
    under 90°; with d₁₂ d₁₃ d₂₃ < 0 the formulas still give unit orthogonal — wrong — directions. They are NaN
    now. (The opposite octant, all coordinates negative, has the same image angles: it is §4.4's sign ε, told
    apart only by the plates being opaque, and the cell's camera cannot be behind them.)"""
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
    from vs_lines.servo.cell_plant import _orientation_failure
    from vs_lines.vision.result import Status, VisionResult

    def result(eye):
        f = _view(eye, rng)
        return VisionResult(Status.TRACKED, "", (), f, np.zeros((3, 3)), np.zeros(2), np.zeros(2), np.zeros(3))

    assert "outside the trihedron's octant" in _orientation_failure(result(np.array([0.5, -0.4, 0.6])))
    assert "plate's plane" in _orientation_failure(result(np.array([0.5, 0.4, 0.6])))
    assert "plate's plane" in _orientation_failure(None)
