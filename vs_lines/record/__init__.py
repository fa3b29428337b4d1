"""Rerun recordings (.rrd): every rerun call of vs-lines lives in this room, with one entity-path scheme
(:mod:`vs_lines.record.paths`) and a blueprint written in code."""

from vs_lines.record.blueprint import servo_blueprint
from vs_lines.record.recorder import (
    log_camera_path,
    log_cycle,
    log_desired_lines,
    log_scene,
    log_series_styles,
    log_trajectory,
    open_recording,
)

__all__ = ["log_camera_path", "log_cycle", "log_desired_lines", "log_scene", "log_series_styles",
           "log_trajectory", "open_recording", "servo_blueprint"]
