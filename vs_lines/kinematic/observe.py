"""Exact features of a line set seen by the ideal camera and laser: what a perfect vision system would output."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vs_lines.geometry.camera import project, project_segments
from vs_lines.geometry.features import LineFeatures
from vs_lines.geometry.laser import LaserLine
from vs_lines.geometry.line import plucker_arrays
from vs_lines.geometry.se3 import inverse, transform_points
from vs_lines.geometry.vectors import Array, normalize
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.model.part import LineSet


class Observation(NamedTuple):
    """One ideal measurement, per run (...)."""

    features: LineFeatures
    depth: Array  #: (..., n) true depths h_i [m] (for eq 47 with known depths and for tests)
    lines_in_view: Array  #: (..., n) each line in view and finite
    in_view: Array  #: (...) every line and the junction in view (always True for an unbounded camera)
    spot_px: Array  #: (..., 2) laser spot in the image [px], NaN when it misses the part or the image
    points_xy: Array  #: (..., m, 2) the line set's end points in normalized image coordinates (point IBVS)
    points_depth: Array  #: (..., m) their depths Z [m]
    starts_camera: Array  #: (..., n, 3) segment starts in the camera frame [m] (to re-measure from pixels)
    ends_camera: Array  #: (..., n, 3) segment ends in the camera frame [m]
    junction_camera: Array  #: (..., 3) the junction in the camera frame [m] (NaN without one)
    spot_camera: Array  #: (..., 3) the laser spot in the camera frame [m] (NaN when it misses)


def observe(
    T_part_camera: Array, lines: LineSet, camera: IdealCamera, laser: LaserPointer, laser_line: LaserLine | None
) -> Observation:
    """Features h̲_i, u̲_i, u̲_l and s of ``lines`` from camera poses (..., 4, 4) [T_part_camera].

    The laser coordinate is NaN while no ``laser_line`` has been learned yet.
    """
    R_pc, t_pc = T_part_camera[..., :3, :3], T_part_camera[..., None, :3, 3]
    n, m = len(lines.starts), len(lines.points)
    with np.errstate(invalid="ignore", divide="ignore"):
        # every part-frame point at once, as rows: X_camera = R_pcᵀ (X_part − t_pc)
        camera_points = (lines.key_points - t_pc) @ R_pc  # (..., 2n + m [+ 1], 3)
        starts, ends = camera_points[..., :n, :], camera_points[..., n:2 * n, :]
        points = camera_points[..., 2 * n:2 * n + m, :]
        u, h, depth = plucker_arrays(starts, lines.directions @ R_pc)
        lines_in_view = camera.lines_in_view(starts, ends) & np.isfinite(h).all(-1)
        in_view = np.asarray(lines_in_view.all(-1))
        if lines.junction is not None:
            junction_c = camera_points[..., -1, :]
            junction = normalize(junction_c)
            in_view = np.asarray(in_view & camera.sees_unguarded(junction_c))
        else:
            junction_c = junction = np.full(T_part_camera.shape[:-2] + (3,), np.nan)
        spot_c = laser.cast_camera(T_part_camera, lines.planes)
        spot_px = np.where(camera.sees_unguarded(spot_c)[..., None], project(camera.K, spot_c), np.nan)
        s = laser_line.coordinate(spot_px) if laser_line is not None else np.full(spot_px.shape[:-1], np.nan)
        points_xy = points[..., :2] / points[..., 2:3]
    features = LineFeatures(h=h, u=u, junction=junction, laser=s)
    return Observation(features, depth, lines_in_view, in_view, spot_px, points_xy, points[..., 2], starts, ends,
                       junction_c, spot_c)


def image_segments(T_part_camera: Array, lines: LineSet, camera: IdealCamera) -> Array:
    """The line segments as the ideal camera images them, (..., n, 2, 2) [px] (clipped to z > 0, else NaN)."""
    T_camera_part = inverse(T_part_camera)[..., None, :, :]
    starts = transform_points(T_camera_part, lines.starts)
    ends = transform_points(T_camera_part, lines.ends)
    return project_segments(camera.K, starts, ends)


def junction_pixels(T_part_camera: Array, lines: LineSet, camera: IdealCamera) -> Array:
    """The junction in the image (..., 2) [px]; NaN for line sets without one."""
    if lines.junction is None:
        return np.full(T_part_camera.shape[:-2] + (2,), np.nan)
    return project(camera.K, transform_points(inverse(T_part_camera), lines.junction))
