"""Record a weld (rerun .rrd): the glue between :func:`vs_lines.studies.weld.run_weld`'s result and
:mod:`vs_lines.record.weld`, in the part frame of the part as it really stood."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vs_lines.cell.seams import SEAM_NAMES, seam_errors, seam_points
from vs_lines.geometry.se3 import inverse, transform_points
from vs_lines.model.part import orthogonal_trihedron
from vs_lines.record import close_recording, log_scene, log_weld_seam, open_weld_recording
from vs_lines.record.viewing import Viewing
from vs_lines.studies.weld import WeldRun


def record_weld(target: Path | Viewing, run: WeldRun, K: np.ndarray, width: int, height: int) -> None:
    """The part, and per welded seam the true seam, the bead, the measured seam and the errors [mm]."""
    stream = open_weld_recording(target, tuple(weld.name for weld in run.welds))
    length = run.plate_size
    lines = orthogonal_trihedron(length)
    log_scene(stream, lines.starts, lines.ends, lines.faces, K, width, height)
    T_part_world = inverse(run.T_world_part)
    settings = run.settings
    for weld in run.welds:
        k = SEAM_NAMES.index(weld.name)
        true_seam = seam_points(k, np.linspace(0.0, length, 200), run.sag_m, length)[0]
        bead = transform_points(T_part_world, weld.tips + settings.ctwd_m * weld.axes) if len(weld.tips) else \
            np.zeros((0, 3))
        lateral = standoff = np.zeros(0)
        if len(weld.tips):
            errors = seam_errors(run.T_world_part, k, run.sag_m, length, weld.tips, weld.axes,
                                 settings.ctwd_m, math.radians(settings.travel_angle_deg))
            lateral, standoff = errors.lateral * 1e3, errors.standoff * 1e3
        log_weld_seam(stream, weld.name, true_seam, bead, transform_points(T_part_world, weld.path), weld.time,
                      lateral, standoff)
    close_recording(stream)
