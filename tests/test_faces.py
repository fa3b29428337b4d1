"""The ray–parallelogram cast behind the ideal laser spot."""

import numpy as np
import pytest

from vs_lines.errors import GeometryError
from vs_lines.geometry.faces import face_planes, first_hit
from vs_lines.model.part import LineSet


def _brute_force(origin, direction, faces):
    """Nearest λ > 0 by solving corner + α a + β b = o + λ d for each face (3×3 systems)."""
    best = np.nan
    for corner, a, b in faces:
        alpha, beta, lam = np.linalg.solve(np.stack([a, b, -direction], 1), origin - corner)
        if lam > 1e-9 and 0 <= alpha <= 1 and 0 <= beta <= 1 and not lam >= best:
            best = lam
    return best


def test_first_hit_matches_solving_each_face_including_skewed_ones():
    rng = np.random.default_rng(3)
    faces = np.stack([[[0, 0, 0], [0.4, 0, 0], [0.1, 0.3, 0]],  # a skewed parallelogram in z = 0
                      [[0, 0, 0], [0, 0.4, 0], [0, 0, 0.4]],
                      [[0, 0, 0], [0, 0, 0.4], [0.3, 0, 0.1]]], dtype=float)
    planes = face_planes(faces)
    origins = rng.uniform(0.05, 0.6, size=(400, 3))
    directions = -origins + rng.normal(scale=0.2, size=(400, 3))  # roughly towards the junction
    distances = first_hit(origins, directions, planes)
    expected = np.array([_brute_force(o, d, faces) for o, d in zip(origins, directions, strict=True)])
    assert np.isnan(distances).sum() == np.isnan(expected).sum() > 10  # some rays miss every face
    assert np.isfinite(expected).sum() > 200
    np.testing.assert_allclose(distances, expected, rtol=1e-9, atol=1e-12, equal_nan=True)


def test_first_hit_of_no_faces_is_nan_and_degenerate_faces_are_refused():
    assert np.isnan(first_hit(np.zeros((2, 3)), np.ones((2, 3)), face_planes(np.zeros((0, 3, 3))))).all()
    with pytest.raises(GeometryError, match="non-parallel"):
        LineSet(starts=np.zeros((1, 3)), ends=np.ones((1, 3)), faces=[[[0, 0, 0], [1, 0, 0], [2, 0, 0]]])
