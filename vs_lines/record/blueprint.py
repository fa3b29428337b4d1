"""The viewer layout of a vs-lines recording, written in code: image view, 3D cell, the paper's plots."""

from __future__ import annotations

import rerun.blueprint as rrb

from vs_lines.record import paths


def servo_blueprint() -> rrb.Blueprint:
    """Left: the eye-in-hand image (lines, taught lines, junction, laser spot) above the 3D cell; right: the
    controls, the errors and the Lyapunov functions over sim time."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(name="eye-in-hand image", origin=paths.IMAGE),
                rrb.Spatial3DView(name="cell", origin="world"),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(name="rotation control Ω [rad/s]", origin=paths.ROTATION_CONTROL),
                rrb.TimeSeriesView(name="translation control V [m/s]", origin=paths.TRANSLATION_CONTROL),
                rrb.TimeSeriesView(name="errors", origin="plots/errors"),
                rrb.TimeSeriesView(name="Lyapunov functions", origin="plots/lyapunov"),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


def replay_blueprint() -> rrb.Blueprint:
    """A replay (``vs-lines track``): left the recorded frame (lines, taught lines, junction, spot) above the
    camera where the replay estimates it; right the camera screw the law computes, the errors against the taught
    frame and the stated bounds, over the frames' time."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(name="recorded frame", origin=paths.IMAGE),
                rrb.Spatial3DView(name="estimated camera (part frame)", origin="world"),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(name="screw v [m/s]", origin=paths.SCREW_V),
                rrb.TimeSeriesView(name="screw ω [rad/s]", origin=paths.SCREW_OMEGA),
                rrb.TimeSeriesView(name="errors", origin="plots/errors"),
                rrb.TimeSeriesView(name="stated 95 % bounds", origin="plots/accuracy"),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
