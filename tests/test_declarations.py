"""One declaration per setting (issue 26): each value below is written once, and every other place that has a
default, a range or a list of choices for it reads that one declaration. Each test reads the declaration and
every reader, and fails when one of them has drifted to its own copy."""

from __future__ import annotations

import argparse
import dataclasses
import inspect

from vs_lines import settings
from vs_lines.kinematic.part import orthogonal_trihedron
from vs_lines.servo.scenario import SCHEMA
from vs_lines.validation import Spec


def _range(spec: Spec) -> tuple[object, ...]:
    """Every field of a :class:`Spec` (a scenario key's documentation and plants left out)."""
    return tuple(getattr(spec, f.name) for f in dataclasses.fields(Spec))


def _default(function: object, parameter: str) -> object:
    return inspect.signature(function).parameters[parameter].default  # type: ignore[arg-type]


def test_the_plate_size_is_declared_once():
    """[part] plate_size, the cell's PartConfig, its ground truth's edge length and the kinematic trihedron all
    read settings.PLATE_SIZE_M: one default, one range (the cell's 2 m, in both simulators)."""
    from vs_lines import cell as vc
    from vs_lines.cell.config import PartConfig

    spec = settings.PLATE_SIZE_M
    assert _range(SCHEMA["part"]["plate_size"]) == _range(spec)
    assert PartConfig().plate_size == spec.default == vc.EDGE_LENGTH
    assert _default(orthogonal_trihedron, "plate_size") == spec.default
    assert PartConfig(plate_size=spec.high).plate_size == spec.high


def _field_default(cls: type, name: str) -> object:
    return next(f.default for f in dataclasses.fields(cls) if f.name == name)


def test_render_ahead_is_declared_once():
    """[cell] render_ahead, the cell loop's settings and the camera and session built without the loop's say all
    default to settings.RENDER_AHEAD (they defaulted to false while the scenario said true)."""
    from vs_lines.servo import cell_run
    from vs_lines.servo.cell_camera import Camera
    from vs_lines.servo.cell_loop import CellLoopConfig

    spec = settings.RENDER_AHEAD
    assert _range(SCHEMA["cell"]["render_ahead"]) == _range(spec)
    assert _field_default(CellLoopConfig, "render_ahead") is spec.default
    assert _default(Camera, "render_ahead") is spec.default
    assert _default(cell_run.open_session, "render_ahead") is spec.default


def test_the_render_profile_is_declared_once():
    """[cell] render, the cell loop's settings, make_renderer's default and the renderer's profiles all read
    settings.RENDER (make_renderer defaulted to quality while the scenario says progressive)."""
    from vs_lines.cell.render import PROFILES, make_renderer
    from vs_lines.servo.cell_loop import CellLoopConfig

    spec = settings.RENDER
    assert _range(SCHEMA["cell"]["render"]) == _range(spec)
    assert _field_default(CellLoopConfig, "profile") == spec.default
    assert _default(make_renderer, "profile") == spec.default
    assert PROFILES == spec.choices


def _render_options() -> dict[str, argparse.Action]:
    """The ``--render`` option of every command of the CLI that has one."""
    from vs_lines.cli import _parser

    commands = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction))
    return {name: action for name, command in commands.choices.items() for action in command._actions
            if "--render" in action.option_strings}


def test_every_render_option_offers_the_declared_profiles():
    """run, weld and calibrate offer settings.RENDER's choices (weld and calibrate lacked progressive); run and
    weld default to the scenario's [cell] render, calibrate to settings.CALIBRATION_RENDER, as calibrate()."""
    from vs_lines.servo.calibrate import calibrate

    options = _render_options()
    assert set(options) == {"run", "weld", "calibrate"}
    assert all(tuple(option.choices) == settings.RENDER.choices for option in options.values())
    assert options["run"].default is None and options["weld"].default is None
    assert options["calibrate"].default == _default(calibrate, "profile") == settings.CALIBRATION_RENDER
    assert settings.CALIBRATION_RENDER in settings.RENDER.choices
