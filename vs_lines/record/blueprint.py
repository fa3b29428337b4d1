"""The viewer layout of a vs-lines recording, written in code: image view, 3D cell, the paper's plots."""

from __future__ import annotations

import rerun.blueprint as rrb

from vs_lines.record import paths


def servo_blueprint() -> rrb.Blueprint:
    """Left: the eye-in-hand image (lines, taught lines, junction, laser spot) above the 3D cell; right: the
    controls, the errors and the Lyapunov functions over sim time."""
    return _image_scene_plots("eye-in-hand image", "cell", [
        ("rotation control Ω [rad/s]", paths.ROTATION_CONTROL),
        ("translation control V [m/s]", paths.TRANSLATION_CONTROL),
        ("feature errors Σ‖u−u*‖, Σ‖h−h*‖ (unitless)", "plots/errors"),
        ("laser error |s−s*| [px]", "plots/laser"),
        ("Lyapunov functions L_u, L_h (unitless)", "plots/lyapunov"),
    ])


def replay_blueprint() -> rrb.Blueprint:
    """A replay (``vs-lines track``): left the recorded frame (lines, taught lines, junction, spot) above the
    camera where the replay estimates it; right the camera screw the law computes, the errors against the taught
    frame and the stated bounds, over the frames' time."""
    return _image_scene_plots("recorded frame", "estimated camera (part frame)", [
        ("screw v [m/s]", paths.SCREW_V),
        ("screw ω [rad/s]", paths.SCREW_OMEGA),
        ("feature errors Σ‖u−u*‖, Σ‖h−h*‖ (unitless)", "plots/errors"),
        ("laser error |s−s*| [px]", "plots/laser"),
        ("stated 95 % bounds [mm, °]", "plots/accuracy"),
    ])


def _image_scene_plots(image: str, scene: str, plots: list[tuple[str, str]]) -> rrb.Blueprint:
    """The layout both share: the camera's image above the 3D scene on the left, time series (name, origin)
    stacked on the right."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(name=image, origin=paths.IMAGE),
                rrb.Spatial3DView(name=scene, origin="world"),
            ),
            rrb.Vertical(*(rrb.TimeSeriesView(name=name, origin=origin) for name, origin in plots)),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
