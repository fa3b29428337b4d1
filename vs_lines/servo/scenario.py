"""Scenario files (TOML): the taught pose, the initial pose, gains, camera, laser and run settings.

The README documents every key; :data:`SCHEMA` is the single source of their types, ranges and defaults.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from vs_lines.cell.config import CameraConfig, CellConfig, LaserConfig
from vs_lines.control.activation import Activation, ScheduleConfig
from vs_lines.control.gains import Gains
from vs_lines.control.laws import BaselineConfig
from vs_lines.control.line_ibvs import INTERACTION_AT
from vs_lines.errors import GeometryError, ScenarioError, VsLinesError
from vs_lines.geometry.laser import laser_beam
from vs_lines.geometry.se3 import look_at, make_pose, so3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.part import orthogonal_trihedron
from vs_lines.kinematic.sensors import DEFAULT_LASER_BASELINE_M, DEFAULT_LASER_TILT_DEG, IdealCamera, LaserPointer
from vs_lines.resources import data_dir
from vs_lines.servo.cell_loop import CellLoopConfig, Imaging
from vs_lines.servo.floor import StopOverrides
from vs_lines.servo.schema import Key, validate
from vs_lines.servo.simulate import KinematicSetup

_SCHEDULE = ScheduleConfig()
_GAINS = Gains()
_CAMERA = IdealCamera()

SCHEMA: dict[str, dict[str, Key]] = {
    "": {
        "name": Key("str", "", doc="scenario name (default: the file name)"),
        "description": Key("str", "", doc="one line shown by `vs-lines scenarios`"),
    },
    "desired": {
        "distance": Key("float", None, 0.0, 10.0, True, unit="m", doc="camera centre to junction"),
        "view_direction": Key("vec3", None, doc="from the camera toward the junction, part frame"),
        "up": Key("vec3", None, doc="part-frame direction that appears up in the image"),
    },
    "initial": {
        "translation": Key("vec3", None, unit="m", doc="initial camera position in the desired camera frame"),
        "rotation_vector": Key("vec3", None, unit="rad", doc="initial camera orientation, same frame"),
    },
    "control": {
        "mu_u": Key("float", _GAINS.mu_u, 0.0, None, True, unit="1/s", doc="rotation gain, eq (43)"),
        "mu_h": Key("float", _GAINS.mu_h, 0.0, None, True, unit="1/s", doc="translation gain, eq (49)"),
        "mu_l": Key("float", _GAINS.mu_l, 0.0, None, True, unit="1/s", doc="depth gain, eq (53)"),
        "activation": Key("choice", _SCHEDULE.mode.value, choices=tuple(a.value for a in Activation),
                          doc="when translation acts (§3.2, §4.5)"),
        "translation_law": Key("choice", "trihedron", choices=("trihedron", "depth_weighted"),
                               doc="eq (49), or eq (47) with the desired depths"),
        "translation_threshold": Key("float", None, 0.0, None, True, optional=True,
                                     doc="orientation error Σ‖u−u*‖ that ends the rotation phase (T_Ω); "
                                         f"default: {_SCHEDULE.translation_threshold:g}, raised to 5 noise floors"),
        "depth_threshold": Key("float", None, 0.0, None, True, optional=True,
                               doc="partial-pose error Σ‖u−u*‖ + Σ‖h−h*‖ that starts depth control; "
                                   f"default: {_SCHEDULE.depth_threshold:g}, raised to 5 noise floors"),
        "ramp_time": Key("float", _SCHEDULE.ramp_time, 0.0, None, True, unit="s", doc="smooth schedule ramp"),
    },
    "camera": {
        "fovy": Key("float", _CAMERA.fovy_deg, 0.0, 179.0, True, unit="deg", doc="vertical field of view"),
        "width": Key("int", _CAMERA.width, 16, 8192, unit="px"),
        "height": Key("int", _CAMERA.height, 16, 8192, unit="px"),
        "unbounded": Key("bool", _CAMERA.unbounded, doc="infinite image plane: features never leave the view"),
        "min_visible_fraction": Key("float", _CAMERA.min_visible_fraction, 0.0, 1.0, True,
                                    doc="share of each edge that must stay in the image"),
    },
    "laser": {
        "enabled": Key("bool", True, doc="depth control from the laser spot (§4.2)"),
        "baseline": Key("float", DEFAULT_LASER_BASELINE_M, 0.0, 0.5, True, unit="m",
                        doc="laser origin along the camera's +x axis"),
        "tilt_deg": Key("float", DEFAULT_LASER_TILT_DEG, -60.0, 60.0, unit="deg",
                        doc="beam tilt about the camera's y axis, towards the optical axis"),
    },
    "baseline": {
        "gain": Key("float", BaselineConfig.gain, 0.0, None, True, unit="1/s", doc="λ of the baseline laws"),
        "interaction_at": Key("choice", BaselineConfig.interaction_at, choices=INTERACTION_AT,
                              doc="IBVS interaction matrix at the current, desired or mean features"),
    },
    "cell": {
        "render": Key("choice", "quality", choices=("quality", "fast"),
                      doc="render profile: anti-aliased, or no multisampling and no shadows"),
        "driving": Key("choice", "physics", choices=("physics", "kinematic"),
                       doc="joint velocities through actuators and physics, or integrated directly"),
        "max_steps": Key("int", 1500, 1, 1_000_000, doc="step budget in the cell"),
        "lost_cycles": Key("int", 0, 0, 100_000, doc="cycles a lost edge is waited for (arm still) before stopping"),
    },
    "part": {
        "plate_size": Key("float", 0.4, 0.0, 10.0, True, unit="m", doc="side of the trihedron's plates"),
    },
    "run": {
        "dt": Key("float", 0.02, 0.0, 1.0, True, unit="s", doc="control period"),
        "max_steps": Key("int", 5000, 1, 10_000_000, doc="step budget"),
        "tol_orientation": Key("float", None, 0.0, None, True, optional=True,
                               doc="converged: Σ‖u−u*‖ within this; default: 3 noise floors"),
        "tol_image": Key("float", None, 0.0, None, True, optional=True,
                         doc="converged: Σ‖h−h*‖ within this; default: 3 noise floors"),
        "tol_laser_px": Key("float", None, 0.0, None, True, optional=True, unit="px",
                            doc="converged: |s−s*| within this; default: 3 noise floors"),
        "settle_steps": Key("int", 10, 1, 100_000, doc="cycles the errors must stay within the tolerances"),
    },
    "imaging": {
        "noise_sigma": Key("float", 0.0, 0.0, 100.0, unit="grey levels",
                           doc="Gaussian sensor noise added to every rendered frame (cell), fresh each frame"),
        "exposure": Key("float", 1.0, 0.0, 10.0, True, doc="gain on every rendered frame (cell); 0.6: under-exposed"),
    },
}


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: ``values[section][key]`` with every default filled in."""

    name: str
    description: str
    source: str
    values: dict[str, dict[str, Any]]

    def desired_pose(self) -> Array:
        """T_part_camera* (4, 4): the camera at ``distance`` from the junction (part origin), looking along
        ``view_direction`` with ``up`` up in the image."""
        d = self.values["desired"]
        direction = np.asarray(d["view_direction"])
        try:
            eye = -d["distance"] * direction / np.linalg.norm(direction)
            return look_at(eye, direction, d["up"])
        except (GeometryError, FloatingPointError) as exc:
            raise ScenarioError(f"{self.source}: [desired] {exc}") from None

    def initial_pose(self) -> Array:
        """T_part_camera(0) (4, 4) = T_part_camera* · T_desired_initial."""
        i = self.values["initial"]
        return self.desired_pose() @ make_pose(so3_exp(np.asarray(i["rotation_vector"])), i["translation"])

    def schedule(self, activation: str | None = None) -> ScheduleConfig:
        """The activation schedule (its latches' design defaults; the loop raises them to the noise floor)."""
        c = self.values["control"]
        return ScheduleConfig(Activation(activation or c["activation"]), ramp_time=c["ramp_time"])

    def stop_overrides(self) -> StopOverrides:
        """The tolerances and latches this scenario sets itself (None where the noise floor sets them)."""
        c, run = self.values["control"], self.values["run"]
        return StopOverrides(run["tol_orientation"], run["tol_image"], run["tol_laser_px"],
                             c["translation_threshold"], c["depth_threshold"])

    def kinematic_setup(self, activation: str | None = None, max_steps: int | None = None,
                        controller: str = "plucker") -> KinematicSetup:
        """The ideal-camera simulator's setup, with optional overrides from the command line."""
        c, cam, las, run, base = (self.values[k] for k in ("control", "camera", "laser", "run", "baseline"))
        try:
            laser = LaserPointer(*laser_beam(las["baseline"], las["tilt_deg"])) if las["enabled"] else None
            return KinematicSetup(
                lines=orthogonal_trihedron(self.values["part"]["plate_size"]),
                camera=IdealCamera(cam["fovy"], cam["width"], cam["height"], cam["unbounded"],
                                   cam["min_visible_fraction"]),
                laser=laser,
                gains=Gains(c["mu_u"], c["mu_h"], c["mu_l"]),
                schedule=self.schedule(activation),
                translation_law=c["translation_law"],
                controller=controller,
                baseline=BaselineConfig(base["gain"], base["interaction_at"]),
                dt=run["dt"],
                max_steps=max_steps if max_steps is not None else run["max_steps"],
                overrides=self.stop_overrides(),
                settle_steps=run["settle_steps"],
            )
        except GeometryError as exc:
            raise ScenarioError(f"{self.source}: {exc}") from None


    def cell_config(self, driving: Literal["physics", "kinematic"] | None = None) -> CellConfig:
        """The MuJoCo cell: the scenario's camera and laser, the default part pose and arm rig."""
        cam, las, cell = self.values["camera"], self.values["laser"], self.values["cell"]
        try:
            return CellConfig(camera=CameraConfig(cam["fovy"], cam["width"], cam["height"]),
                              laser=LaserConfig(baseline_m=las["baseline"], tilt_deg=las["tilt_deg"]),
                              driving=driving or cell["driving"],
                              offscreen=(max(640, cam["width"]), max(480, cam["height"])))
        except VsLinesError as exc:
            raise ScenarioError(f"{self.source}: {exc}") from None

    def cell_loop(self, activation: str | None = None, max_steps: int | None = None,
                  render: Literal["quality", "fast"] | None = None, controller: str = "plucker",
                  seed: int = 0) -> CellLoopConfig:
        """The closed loop's settings in the cell, with optional overrides from the command line."""
        c, cell, run, base = (self.values[k] for k in ("control", "cell", "run", "baseline"))
        imaging = self.values["imaging"]
        return CellLoopConfig(
            gains=Gains(c["mu_u"], c["mu_h"], c["mu_l"]), schedule=self.schedule(activation),
            controller=controller, baseline=BaselineConfig(base["gain"], base["interaction_at"]),
            dt=run["dt"], max_steps=max_steps if max_steps is not None else cell["max_steps"],
            overrides=self.stop_overrides(), settle_steps=run["settle_steps"], profile=render or cell["render"],
            imaging=Imaging(imaging["noise_sigma"], imaging["exposure"], seed), lost_cycles=cell["lost_cycles"],
        )


def builtin_scenarios() -> dict[str, Path]:
    """The built-in scenario files by name."""
    return {path.stem: path for path in sorted(data_dir("scenes").glob("*.toml"))}


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A built-in scenario by name, or a TOML file by path; :class:`ScenarioError` on any bad input."""
    builtin = builtin_scenarios()
    path = builtin.get(str(name_or_path), Path(name_or_path))
    if not path.is_file():
        names = ", ".join(builtin)
        raise ScenarioError(f"scenario {str(name_or_path)!r} is neither a built-in name ({names}) nor a file")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot be read: {exc.strerror}") from None
    values = validate(data, SCHEMA, str(path))
    top = values.pop("")
    return Scenario(top["name"] or path.stem, top["description"], str(path), values)
