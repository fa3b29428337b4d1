"""Shared fixtures: seeded random lines, screws and poses."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before any test module imports MuJoCo: offscreen rendering, no display

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from vs_lines.geometry import BinormalizedLine  # noqa: E402


def random_line(rng: np.random.Generator) -> BinormalizedLine:
    """A random line 0.2-3 m from the optical centre, in front of the camera."""
    point = rng.uniform([-1.0, -1.0, 0.3], [1.0, 1.0, 3.0])
    return BinormalizedLine.from_point_direction(point, rng.normal(size=3))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20260113)


@pytest.fixture(scope="module")
def scene():
    """A rendered cell with its renderer (quality profile), for the vision tests of one module."""
    from test_vision_scenes import make_scene

    rendered = make_scene()
    yield rendered
    rendered.renderer.close()


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """Say which tests the default `-m 'not ray'` left out and how to run them (CI runs them in a step of their
    own), so that a test needing Ray is never dropped without a word."""
    ray_tests = [item for item in terminalreporter.stats.get("deselected", []) if item.get_closest_marker("ray")]
    if ray_tests:
        terminalreporter.write_line(f"{len(ray_tests)} test(s) marked ray deselected (they need Ray): "
                                    'pip install ".[ray]" && python -m pytest -m ray')
