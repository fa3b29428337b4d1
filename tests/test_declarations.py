"""One declaration per setting (issue 26): each value below is written once, and every other place that has a
default, a range or a list of choices for it reads that one declaration. Each test reads the declaration and
every reader, and fails when one of them has drifted to its own copy."""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import typing

import numpy as np

from vs_lines import settings
from vs_lines.config.scenario import SCHEMA
from vs_lines.model.part import orthogonal_trihedron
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
    from vs_lines.plants import cell_run
    from vs_lines.plants.cell_camera import Camera
    from vs_lines.plants.cell_loop import CellLoopConfig

    spec = settings.RENDER_AHEAD
    assert _range(SCHEMA["cell"]["render_ahead"]) == _range(spec)
    assert _field_default(CellLoopConfig, "render_ahead") is spec.default
    assert _default(Camera, "render_ahead") is spec.default
    assert _default(cell_run.open_session, "render_ahead") is spec.default


def test_the_render_profile_is_declared_once():
    """[cell] render, the cell loop's settings, make_renderer's default and the renderer's profiles all read
    settings.RENDER (make_renderer defaulted to quality while the scenario says progressive)."""
    from vs_lines.cell.render import PROFILES, make_renderer
    from vs_lines.plants.cell_loop import CellLoopConfig

    spec = settings.RENDER
    assert _range(SCHEMA["cell"]["render"]) == _range(spec)
    assert _field_default(CellLoopConfig, "profile") == spec.default
    assert _default(make_renderer, "profile") == spec.default
    assert PROFILES == spec.choices == typing.get_args(settings.Profile)  # the type's values are the choices


def _render_options() -> dict[str, argparse.Action]:
    """The ``--render`` option of every command of the CLI that has one."""
    from vs_lines.cli import _parser

    commands = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction))
    return {name: action for name, command in commands.choices.items() for action in command._actions
            if "--render" in action.option_strings}


def test_every_render_option_offers_the_declared_profiles():
    """run, weld and calibrate offer settings.RENDER's choices (weld and calibrate lacked progressive); run and
    weld default to the scenario's [cell] render, calibrate to settings.CALIBRATION_RENDER, as calibrate()."""
    from vs_lines.studies.calibrate import calibrate

    options = _render_options()
    assert set(options) == {"run", "weld", "calibrate"}
    assert all(tuple(option.choices) == settings.RENDER.choices for option in options.values())
    assert options["run"].default is None and options["weld"].default is None
    assert options["calibrate"].default == _default(calibrate, "profile") == settings.CALIBRATION_RENDER
    assert settings.CALIBRATION_RENDER in settings.RENDER.choices


def _with_singular_values(rng: np.random.Generator, values: np.ndarray, rows: int) -> np.ndarray:
    """A random (rows, 6) matrix with the given singular values."""
    U, _ = np.linalg.qr(rng.normal(size=(rows, 6)))
    V, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    return (U * values) @ V.T


def test_every_ibvs_law_takes_the_one_step_and_its_one_rcond(rng):
    """Point, (ρ, θ) line and line + laser IBVS are v = −λ L⁺ e through ibvs_step, truncating at IBVS_RCOND: an
    L whose sixth singular value is just below it gets no step along that direction, whichever law (point IBVS
    had its own 1e-8 and inverted it); one just above it is inverted."""
    from vs_lines.control.ibvs import IBVS_RCOND, ibvs_step
    from vs_lines.control.line_ibvs import line_feature_error, line_ibvs_control, line_laser_ibvs_control
    from vs_lines.control.point_ibvs import point_ibvs_control

    xy, xy_star = rng.normal(size=(2, 4, 2))
    h, h_star = (n / np.linalg.norm(n, axis=-1, keepdims=True) for n in rng.normal(size=(2, 3, 3)))
    s, s_star = 12.0, 10.5
    for ratio, truncated in ((0.5 * IBVS_RCOND, True), (2.0 * IBVS_RCOND, False)):
        values = np.array([3.0, 2.0, 1.5, 1.0, 0.5, 3.0 * ratio])
        L_points, L_lines, L_laser = (_with_singular_values(rng, values, rows) for rows in (8, 6, 7))
        expected = {
            "point": (point_ibvs_control(xy, xy_star, L_points, 0.7),
                      ibvs_step(L_points, (xy - xy_star).reshape(-1), 0.7), L_points),
            "line": (line_ibvs_control(h, h_star, L_lines, 0.7),
                     ibvs_step(L_lines, line_feature_error(h, h_star), 0.7), L_lines),
            "laser": (line_laser_ibvs_control(h, h_star, s, s_star, L_laser, 0.7),
                      ibvs_step(L_laser, np.r_[line_feature_error(h, h_star), s - s_star], 0.7), L_laser),
        }
        for name, (law, step, L) in expected.items():
            np.testing.assert_array_equal(law, step, err_msg=name)
            weakest = np.linalg.svd(L)[2][-1]  # the right singular vector of the smallest singular value
            assert (abs(weakest @ law) < 1e-12) == truncated, (name, ratio)


def test_the_ibvs_algebra_and_the_paper_sign_are_written_once():
    """Only control/ibvs.py takes a pseudo-inverse in the laws, and only geometry/screw.py negates a screw into
    the paper's (V, Ω): the law registry's bare screws and the direction propagation go through it."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "vs_lines"
    takers = sorted(p.name for p in (root / "control").glob("*.py") if "pinv(" in p.read_text(encoding="utf-8"))
    assert takers == ["ibvs.py"]
    for path in (root / "control" / "laws.py", root / "geometry" / "motion.py"):
        assert "paper_screw(" in path.read_text(encoding="utf-8"), path


def test_a_bare_screw_is_reported_in_the_paper_screw_of_geometry_screw(rng):
    """LawSpec.command reports a law's bare camera screw as paper_screw's (V, Ω); the propagated directions turn
    by that Ω (u̇ = Ω × u, eq 20)."""
    from vs_lines.control.laws import LawSpec
    from vs_lines.geometry.motion import propagate_directions
    from vs_lines.geometry.screw import paper_screw
    from vs_lines.geometry.se3 import so3_exp

    screw = rng.normal(size=(2, 6))
    command = LawSpec("bare", lambda *_: screw).command(None, None, None)  # type: ignore[arg-type]
    V, Omega = paper_screw(screw)
    np.testing.assert_array_equal(command.screw, screw)
    np.testing.assert_array_equal(command.V_h, V)
    np.testing.assert_array_equal(command.Omega, Omega)
    assert not command.V_l.any()
    u = rng.normal(size=(2, 3, 3))
    turned = np.einsum("bij,bnj->bni", so3_exp(Omega[0:2] * 0.1), u)
    np.testing.assert_allclose(propagate_directions(u, screw, 0.1), turned, atol=1e-15)


#: The options that override one scenario key, and the key: their help and choices come from its declaration.
OVERRIDES = {"--render": ("cell", "render"), "--activation": ("control", "activation"),
             "--scene": ("scene", "preset"), "--imaging": ("imaging", "preset"), "--robot": ("robot", "model"),
             "--require-mm": ("control", "required_accuracy_mm"),
             "--require-deg": ("control", "required_accuracy_deg"), "--calibration": ("camera", "calibration")}


def test_the_options_that_override_a_scenario_key_take_its_declaration():
    """On every command (calibrate's --render, snapshot's --scene and track's --calibration excepted, which
    are not overrides: the first two have their own defaults, the last is the recorded camera's), an option
    that overrides a scenario key offers the key's choices and says the key, its unit and its documentation:
    --help is written from the declaration, never beside it."""
    from vs_lines.cli import _parser

    commands = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction))
    seen = 0
    for name, command in commands.choices.items():
        for action in command._actions:
            flag = next((f for f in action.option_strings if f in OVERRIDES), None)
            if flag is None or (name, flag) in {("calibrate", "--render"), ("snapshot", "--scene"),
                                                ("track", "--calibration")}:
                continue
            section, key = OVERRIDES[flag]
            declared = SCHEMA[section][key]
            assert tuple(action.choices or ()) == declared.choices, (name, flag)
            shown = " ".join(action.help.replace("%%", "%").split())
            assert f"[{section}] {key}" in shown and " ".join(declared.doc.split()) in shown, (name, flag)
            assert action.default is None, (name, flag)  # the scenario's value unless given
            seen += 1
    assert seen >= 21  # run (9), weld (8), sweep (6): the check saw them
