"""The weld's recording (rerun): the part, each seam as it really is, the bead (the path the torch's contact
point traced), the seam as the cell measured it, and the lateral and standoff errors as series. Part frame
(the recording's world), [m]; errors [mm] over the weld's time [s]."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from vs_lines.geometry.vectors import Array
from vs_lines.record import paths
from vs_lines.record.recorder import open_recording
from vs_lines.record.viewing import Viewing

_BEAD, _MEASURED, _TRUE = [255, 140, 20], [40, 220, 230], [40, 40, 40]
#: Each error series' colour and name: the two that share a seam's panel never share a colour.
_ERRORS = {"lateral": ([250, 130, 40], "lateral [mm]"), "standoff": ([70, 170, 250], "standoff [mm]")}


def weld_blueprint(seams: tuple[str, ...] = ("x", "y", "z")) -> rrb.Blueprint:
    """The part with the beads in 3D beside one error panel per seam (its lateral and standoff errors)."""
    return rrb.Blueprint(rrb.Horizontal(
        rrb.Spatial3DView(name="welded part", origin="world",
                          contents=["+ world/**", f"- {paths.EDGES}", f"- {paths.CAMERA}/**"],  # the beads lie on them
                          overrides={paths.PLATES: rr.Mesh3D.from_fields(albedo_factor=[0.8, 0.8, 0.82, 0.3])},
                          eye_controls=rrb.EyeControls3D(position=[0.85, 0.75, 0.62], look_target=[0.12, 0.12, 0.08],
                                                         eye_up=[0.0, 0.0, 1.0])),
        rrb.Vertical(*(rrb.TimeSeriesView(name=f"seam {name}: torch errors [mm]", origin=f"{paths.WELD_PLOTS}/{name}")
                       for name in seams)),
        column_shares=[2, 1]),
        collapse_panels=True)


def open_weld_recording(target: Path | Viewing, seams: tuple[str, ...] = ("x", "y", "z")) -> rr.RecordingStream:
    """A recording stream to ``target`` (a .rrd path or a :class:`Viewing`) with the weld's blueprint, a panel
    for each of ``seams``."""
    return open_recording(target, "vs-lines-weld", weld_blueprint(seams))


def log_weld_seam(stream: rr.RecordingStream, name: str, true_seam: Array, bead: Array, measured: Array,
                  times: Array, lateral_mm: Array, standoff_mm: Array) -> None:
    """One seam: the true seam (m, 3), the bead (n, 3) and the measured seam (k, 3) [m], static; the errors
    (n,) [mm] at ``times`` (n,) [s]."""
    seam = f"{paths.WELD}/{name}"
    stream.log(f"{seam}/true", rr.LineStrips3D([true_seam], colors=[_TRUE], radii=0.001), static=True)
    if len(bead) > 1:
        stream.log(f"{seam}/bead", rr.LineStrips3D([bead], colors=[_BEAD], radii=0.004), static=True)
    if len(measured):
        stream.log(f"{seam}/measured", rr.Points3D(measured, colors=[_MEASURED], radii=0.0015), static=True)
    if len(times):
        index = [rr.TimeColumn(paths.TIMELINE, duration=np.asarray(times, dtype=float))]
        for series, values in (("lateral", lateral_mm), ("standoff", standoff_mm)):
            color, label = _ERRORS[series]
            stream.log(f"{paths.WELD_PLOTS}/{name}/{series}", rr.SeriesLines(names=[label], colors=[color]),
                       static=True)
            stream.send_columns(f"{paths.WELD_PLOTS}/{name}/{series}", indexes=index,
                                columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))
