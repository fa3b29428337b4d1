"""Tests of ``write_snapshots``: the two PNGs exist at 640×480 and show the trihedron's three shades."""

import cv2
import numpy as np

from vs_lines.studies.snapshot import write_snapshots


def test_snapshots_are_written_and_show_three_plates(tmp_path) -> None:
    """camera.png and cell.png are 640×480; the camera view is mostly three distinct plate shades."""
    paths = write_snapshots(tmp_path / "out")
    assert set(paths) == {"camera", "cell"}
    camera, overview = (np.asarray(cv2.imread(str(paths[name])), dtype=float) for name in ("camera", "cell"))
    assert camera.shape == overview.shape == (480, 640, 3)
    gray = camera.mean(axis=2)
    samples = [gray[100, 150], gray[100, 500], gray[420, 320]]  # wall x, wall y, floor plate
    pairs = [(samples[0], samples[1]), (samples[1], samples[2]), (samples[0], samples[2])]
    assert min(abs(a - b) for a, b in pairs) > 30
    assert np.std(overview) > 10  # the overview is not a blank frame
