"""Write a kinematic run to a rerun recording (.rrd): the glue between its history and :mod:`vs_lines.record`."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vs_lines.errors import VsLinesError
from vs_lines.geometry.se3 import transform_points
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.observe import image_segments, junction_pixels
from vs_lines.plants.kinematic_run import KinematicSetup, SimulationResult
from vs_lines.record import (
    close_recording,
    log_desired_lines,
    log_scene,
    log_series_styles,
    log_trajectory,
    open_recording,
    paths,
)
from vs_lines.record.viewing import Viewing


def record_kinematic_run(path: Path | Viewing, setup: KinematicSetup, result: SimulationResult, T_part_desired: Array,
                         run: int = 0) -> None:
    """Record run ``run`` of a kinematic simulation (which must have kept its history) to ``path`` (a
    .rrd file or a live viewer)."""
    history = result.history
    if history is None:
        raise VsLinesError("recording needs the run's history: simulate(..., keep_history=True)")
    camera, lines = setup.camera, setup.lines
    T = history.T_part_camera[:, run]
    stream = open_recording(path)
    try:
        log_scene(stream, lines.starts, lines.ends, lines.faces, camera.K, camera.width, camera.height)
        log_series_styles(stream)
        log_desired_lines(stream, image_segments(T_part_desired, lines, camera))
        beam = np.full((len(T), 2, 3), np.nan)
        if setup.laser is not None:
            beam[:, 0] = transform_points(T, setup.laser.origin)
            beam[:, 1] = setup.laser.cast(T, lines.planes)
        errors = history.errors
        series = {
            paths.ROTATION_CONTROL: history.Omega[:, run],
            paths.TRANSLATION_CONTROL: history.V_h[:, run] + history.V_l[:, run],
            paths.ORIENTATION_ERROR: errors.orientation[:, run],
            paths.IMAGE_ERROR: errors.image[:, run],
            paths.LASER_ERROR: errors.laser_px[:, run],
            paths.LYAPUNOV_U: errors.lyapunov_u[:, run],
            paths.LYAPUNOV_H: errors.lyapunov_h[:, run],
        }
        log_trajectory(stream, history.time, T, image_segments(T, lines, camera), junction_pixels(T, lines, camera),
                       history.spot_px[:, run], beam, series)
    finally:
        close_recording(stream)
