"""Rerun recordings (.rrd) and live viewing: every rerun call of vs-lines lives in this room, with one
entity-path scheme (:mod:`vs_lines.record.paths`) and a blueprint written in code.

The names below load rerun on first use only (PEP 562), so that :mod:`vs_lines.record.viewing` and
:mod:`vs_lines.record.paths` stay importable where rerun is not wanted (the command line of a kinematic run).
"""

from __future__ import annotations

import importlib
from typing import Any

_HOMES = {
    "servo_blueprint": "blueprint",
    **dict.fromkeys(("log_weld_seam", "open_weld_recording"), "weld"),
    **dict.fromkeys(("close_recording", "keep_serving", "log_camera_path", "log_cycle", "log_desired_lines",
                     "log_scene", "log_series_styles", "log_teaching", "log_trajectory", "open_recording"), "recorder"),
}

__all__ = ["close_recording", "keep_serving", "log_camera_path", "log_cycle", "log_desired_lines", "log_scene",
           "log_series_styles", "log_teaching", "log_trajectory", "log_weld_seam", "open_recording",
           "open_weld_recording", "servo_blueprint"]


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_HOMES[name]}"), name)
