"""Scenario files (TOML): the taught pose, the initial pose, gains, camera, laser and run settings.

The README documents every key; :data:`SCHEMA` is the single source of their types, ranges and defaults.
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, TypeVar

import numpy as np

from vs_lines import settings
from vs_lines.control.activation import SCHEDULE_FIELDS, ScheduleConfig
from vs_lines.control.gains import GAIN, Gains
from vs_lines.control.laws import BASELINE_FIELDS, BaselineConfig, LawSpec
from vs_lines.errors import GeometryError, ScenarioError, VsLinesError
from vs_lines.geometry.distortion import render_margin
from vs_lines.geometry.se3 import look_at, make_pose, so3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.part import orthogonal_trihedron
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.resources import data_dir
from vs_lines.scenery import PRESET as SCENE_PRESET
from vs_lines.scenery import SCENE, SCENE_DOCS, SceneConfig, scene_preset
from vs_lines.servo.cell_loop import CellLoopConfig
from vs_lines.servo.floor import StopOverrides
from vs_lines.servo.imaging import FIELDS as IMAGING
from vs_lines.servo.imaging import PRESET, Imaging
from vs_lines.servo.schema import Key, validate
from vs_lines.servo.simulate import KinematicSetup

if TYPE_CHECKING:  # the cell imports MuJoCo: only cell_config() loads it
    from vs_lines.cell.config import CellConfig

T = TypeVar("T")
_SCHEDULE = ScheduleConfig()
_GAINS = Gains()
_CAMERA = IdealCamera()
#: [camera] keys of a calibrated camera's intrinsics [px]: all four or none.
_PINHOLE_KEYS = ("fx", "fy", "cx", "cy")
_BASELINE = BaselineConfig()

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
        "mu_u": Key.of(GAIN, "rotation gain, eq (43)", default=_GAINS.mu_u),
        "mu_h": Key.of(GAIN, "translation gain, eq (49)", default=_GAINS.mu_h),
        "mu_l": Key.of(GAIN, "depth gain, eq (53)", default=_GAINS.mu_l),
        "activation": Key.of(SCHEDULE_FIELDS["mode"], "when translation acts (§3.2, §4.5)",
                             default=_SCHEDULE.mode.value),
        "translation_law": Key("choice", "trihedron", choices=("trihedron", "depth_weighted"),
                               doc="eq (49), or eq (47) with the desired depths"),
        "translation_threshold": Key("float", None, 0.0, None, True, optional=True,
                                     doc="orientation error Σ‖u−u*‖ that ends the rotation phase (T_Ω); "
                                         f"default: {_SCHEDULE.translation_threshold:g}, raised to 5 noise floors"),
        "depth_threshold": Key("float", None, 0.0, None, True, optional=True,
                               doc="partial-pose error Σ‖u−u*‖ + Σ‖h−h*‖ that starts depth control; "
                                   f"default: {_SCHEDULE.depth_threshold:g}, raised to 5 noise floors"),
        "ramp_time": Key.of(SCHEDULE_FIELDS["ramp_time"], "smooth schedule ramp", default=_SCHEDULE.ramp_time),
    },
    "camera": {
        "fovy": Key.of(settings.FOVY_DEG, "vertical field of view"),
        "width": Key.of(settings.WIDTH_PX),
        "height": Key.of(settings.HEIGHT_PX),
        **{name: Key("float", None, None, None, optional=True, unit="px",
                     doc=f"{name} of a calibrated camera (all four of fx, fy, cx, cy, or none: then from fovy)")
           for name in _PINHOLE_KEYS},
        "unbounded": Key("bool", _CAMERA.unbounded, doc="infinite image plane: features never leave the view"),
        "min_visible_fraction": Key.of(settings.MIN_VISIBLE_FRACTION, "share of each edge that must stay in the "
                                       "image"),
    },
    "laser": {
        "enabled": Key("bool", True, doc="depth control from the laser spot (§4.2)"),
        "baseline": Key.of(settings.LASER_BASELINE_M, "laser origin along the camera's +x axis"),
        "tilt_deg": Key.of(settings.LASER_TILT_DEG, "beam tilt about the camera's y axis, towards the optical axis"),
    },
    "baseline": {
        "gain": Key.of(BASELINE_FIELDS["gain"], "λ of the baseline laws", default=_BASELINE.gain),
        "interaction_at": Key.of(BASELINE_FIELDS["interaction_at"], "IBVS interaction matrix at the current, "
                                 "desired or mean features", default=_BASELINE.interaction_at),
    },
    "cell": {
        "render": Key.of(settings.RENDER, "render profile: progressive (one sample per pixel and frame, 8 averaged "
                         "while the view holds still), quality (8× multisampling, shadows) or fast (one sample)"),
        "render_ahead": Key.of(settings.RENDER_AHEAD, "render each frame while the vision and the law work on the "
                               "last one: frames reach the vision one cycle later ([imaging] latency_cycles + 1)"),
        "driving": Key.of(settings.DRIVING, "joint velocities through actuators and physics, or integrated directly"),
        "max_steps": Key("int", 1500, 1, 1_000_000, doc="step budget in the cell"),
        "lost_cycles": Key("int", 0, 0, 100_000, doc="cycles a lost edge is waited for (arm still) before stopping"),
    },
    "part": {
        "plate_size": Key("float", 0.4, 0.0, 10.0, True, unit="m", doc="side of the trihedron's plates"),
        "position": Key("vec3", None, unit="m", optional=True,
                        doc="the part frame's origin (the junction) in the world, in the cell; default: the cell's"),
        "rotation_vector": Key("vec3", None, unit="rad", optional=True,
                               doc="the part frame's orientation in the world, in the cell; default: the cell's"),
    },
    "run": {
        "dt": Key("float", 0.02, 0.0, 1.0, True, unit="s", doc="control period"),
        "max_steps": Key("int", 5000, 1, 10_000_000, doc="step budget"),
        "tol_orientation": Key("float", None, 0.0, None, True, optional=True,
                               doc="converged: Σ‖u−u*‖ settled within this; default: the noise floor"),
        "tol_image": Key("float", None, 0.0, None, True, optional=True,
                         doc="converged: Σ‖h−h*‖ settled within this; default: the noise floor"),
        "tol_laser_px": Key("float", None, 0.0, None, True, optional=True, unit="px",
                            doc="converged: |s−s*| settled within this; default: the noise floor"),
        "settle_steps": Key("int", 10, 1, 100_000, doc="cycles over which the errors must have settled"),
    },
    "imaging": {
        "preset": Key.of(PRESET, "the camera's image formation: ideal render, a machine-vision camera, a cheap one "
                         "(its values: vs_lines/servo/imaging.py); the keys below override it one by one"),
        "noise_sigma": Key.of(IMAGING["noise_sigma"], "shot + read sensor noise at mid-grey (variance "
                              "σ²(¼ + ¾ s/128) at signal s), fresh each frame", default=None, optional=True),
        "exposure": Key.of(IMAGING["exposure"], "gain on the irradiance; 0.6: under-exposed", default=None,
                           optional=True),
        "blur_sigma_px": Key.of(IMAGING["blur_sigma_px"], "defocus: σ of a Gaussian blur", default=None,
                                optional=True),
        "distortion": Key.of(IMAGING["distortion"], "lens distortion [k1, k2, p1, p2, k3], OpenCV's model; the "
                             "vision undistorts with the same coefficients", default=None, optional=True),
        "jpeg_quality": Key.of(IMAGING["jpeg_quality"], "JPEG stream quality, 0: uncompressed", default=None,
                               optional=True),
        "latency_cycles": Key.of(IMAGING["latency_cycles"], "frames reach the vision this many control cycles "
                                 "after they were taken", default=None, optional=True),
    },
    "scene": {
        "preset": Key.of(SCENE_PRESET, "the cell around the part: the ideal cell, or a shop floor "
                         "(vs_lines/scenery.py)"),
        **{name: Key.of(SCENE[name], doc, default=None, optional=True) for name, doc in SCENE_DOCS.items()},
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

    def kinematic_setup(self, activation: str | None = None, max_steps: int | None = None,
                        controller: str | LawSpec = "plucker") -> KinematicSetup:
        """The ideal-camera simulator's setup, with optional overrides from the command line."""
        c, cam, las, run, base = (self.values[k] for k in ("control", "camera", "laser", "run", "baseline"))
        laser = self._build("laser", LaserPointer.mounted, las["baseline"], las["tilt_deg"],
                            keys={"baseline_m": "[laser] baseline"}) if las["enabled"] else None
        camera = self._build("camera", IdealCamera, cam["fovy"], cam["width"], cam["height"], cam["unbounded"],
                             cam["min_visible_fraction"], self._pinhole(), keys={"fovy_deg": "[camera] fovy"})
        baseline = self._build("baseline", BaselineConfig, base["gain"], base["interaction_at"])
        return self._build("", KinematicSetup,
            lines=orthogonal_trihedron(self.values["part"]["plate_size"]), camera=camera, laser=laser,
            gains=self._gains(), schedule=self.schedule(activation),
            translation_law=c["translation_law"], controller=controller, baseline=baseline, dt=run["dt"],
            max_steps=max_steps if max_steps is not None else run["max_steps"],
            overrides=self.stop_overrides(), settle_steps=run["settle_steps"],
        )

    def scene(self) -> SceneConfig:
        """The [scene] of this scenario: its preset, with the keys the file sets itself."""
        values = dict(self.values["scene"])
        return self._build("scene", scene_preset, values.pop("preset"), **values)

    def with_scene(self, preset: str | None) -> Scenario:
        """This scenario with its [scene] preset replaced (``--scene``; None: unchanged); the keys the file sets
        itself stay set, the others follow the new preset."""
        if preset is None:
            return self
        SCENE_PRESET.check(preset, "--scene", ScenarioError)
        return dataclasses.replace(self, values={**self.values, "scene": {**self.values["scene"], "preset": preset}})

    def cell_config(self, driving: Literal["physics", "kinematic"] | None = None) -> CellConfig:
        """The MuJoCo cell: the scenario's camera, laser, [scene] and [part] pose, and the arm rig."""
        from vs_lines.cell.config import CameraConfig, CellConfig, LaserConfig, PartConfig  # MuJoCo: cell only

        cam, las, cell = self.values["camera"], self.values["laser"], self.values["cell"]
        camera = self._build("camera", CameraConfig, cam["fovy"], cam["width"], cam["height"], self._pinhole(),
                             keys={"fovy_deg": "[camera] fovy"})
        laser = self._build("laser", LaserConfig, baseline_m=las["baseline"], tilt_deg=las["tilt_deg"],
                            keys={"baseline_m": "[laser] baseline"})
        width, height = cam["width"], cam["height"]  # a distorting lens samples a wider ideal render
        distortion = self.imaging().distortion
        if camera.pinhole is not None and any(distortion):
            raise ScenarioError(f"{self.source}: [camera] fx, fy, cx, cy with [imaging] distortion: a distorting "
                                "lens is rendered wide from fovy; drop one of them (not supported together yet)")
        mx, my = render_margin(distortion, camera.K, width, height)
        placed: dict[str, Any] = {k: np.array(v) for k, v in self.values["part"].items()
                                  if k in ("position", "rotation_vector") and v is not None}
        part = self._build("part", PartConfig, **placed)
        return self._build("cell", CellConfig, camera=camera, laser=laser, driving=driving or cell["driving"],
                           part=part, scene=self.scene(),
                           offscreen=(max(640, width + 2 * mx), max(480, height + 2 * my)))

    def cell_loop(self, activation: str | None = None, max_steps: int | None = None,
                  render: settings.Profile | None = None, controller: str | LawSpec = "plucker",
                  seed: int = 0, render_ahead: bool | None = None) -> CellLoopConfig:
        """The closed loop's settings in the cell, with optional overrides from the command line."""
        cell, run, base = (self.values[k] for k in ("cell", "run", "baseline"))
        return CellLoopConfig(
            gains=self._gains(), schedule=self.schedule(activation), controller=controller,
            baseline=self._build("baseline", BaselineConfig, base["gain"], base["interaction_at"]),
            dt=run["dt"], max_steps=max_steps if max_steps is not None else cell["max_steps"],
            overrides=self.stop_overrides(), settle_steps=run["settle_steps"], profile=render or cell["render"],
            render_ahead=cell["render_ahead"] if render_ahead is None else render_ahead,
            imaging=self.imaging(seed), lost_cycles=cell["lost_cycles"],
        )

    def imaging(self, seed: int = 0) -> Imaging:
        """The camera's image formation: [imaging] preset with the keys the scenario sets, the noise seeded by
        ``seed``; a distortion that folds over inside the [camera]'s image is refused."""
        values, cam = self.values["imaging"], self.values["camera"]
        imaging = self._build("imaging", Imaging.from_preset, values["preset"], seed,
                              **{key: values[key] for key in IMAGING})
        self._build("imaging", imaging.check_lens, cam["fovy"], cam["width"], cam["height"])
        return imaging

    def with_imaging(self, preset: str) -> Scenario:
        """This scenario with [imaging] preset = ``preset`` (the keys it sets itself still override it)."""
        PRESET.check(preset, "--imaging", ScenarioError)
        imaging = {**self.values["imaging"], "preset": preset}
        return dataclasses.replace(self, values={**self.values, "imaging": imaging})

    def stop_overrides(self) -> StopOverrides:
        """The tolerances and latches this scenario sets itself (None where the noise floor sets them)."""
        c, run = self.values["control"], self.values["run"]
        return StopOverrides(run["tol_orientation"], run["tol_image"], run["tol_laser_px"],
                             c["translation_threshold"], c["depth_threshold"])

    def _gains(self) -> Gains:
        c = self.values["control"]
        return self._build("control", Gains, c["mu_u"], c["mu_h"], c["mu_l"])

    def schedule(self, activation: str | None = None) -> ScheduleConfig:
        """The activation schedule of [control]; its latches keep their design defaults here, the loop raises
        them to the noise floor unless the scenario sets them (:meth:`stop_overrides`)."""
        c = self.values["control"]
        return self._build("control", ScheduleConfig, activation or c["activation"], ramp_time=c["ramp_time"],
                           keys={"mode": "[control] activation"})

    def _pinhole(self) -> tuple[float, float, float, float] | None:
        """[camera] (fx, fy, cx, cy), or None; all four or none."""
        cam = self.values["camera"]
        given = [cam[name] for name in _PINHOLE_KEYS]
        if all(v is None for v in given):
            return None
        if any(v is None for v in given):
            missing = [n for n, v in zip(_PINHOLE_KEYS, given, strict=True) if v is None]
            raise ScenarioError(f"{self.source}: [camera] fx, fy, cx, cy come together: add {', '.join(missing)}")
        return tuple(float(v) for v in given)  # type: ignore[return-value]

    def _build(self, section: str, factory: Callable[..., T], *args: Any, keys: Mapping[str, str] | None = None,
               **kwargs: Any) -> T:
        """``factory(*args, **kwargs)``; a library error it raises becomes a :class:`ScenarioError` that names
        this file and the ``[section] key`` its field comes from (``keys`` maps a field to its ``"[section] key"``
        where the names differ)."""
        try:
            return factory(*args, **kwargs)
        except VsLinesError as exc:
            raise ScenarioError(f"{self.source}: {_in_context(exc, section, keys or {})}") from None


def _in_context(exc: VsLinesError, section: str, keys: Mapping[str, str]) -> str:
    """The error's message prefixed by the ``[section] key`` of its field: ``[control] mu_u = 0: must be ...``,
    or ``[camera] fovy: fovy_deg = 200: must be ...`` where the field and the key differ."""
    label = keys.get(exc.field) or (f"[{section}] {exc.field}" if section and exc.field else "")
    if not label:
        return str(exc)
    if label.endswith(f"] {exc.field}"):
        return f"{label[: -len(exc.field)]}{exc}"
    return f"{label}: {exc}"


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
    return scenario_from_dict(data, str(path), default_name=path.stem)


def scenario_from_dict(data: Mapping[str, Any], source: str = "<python>", default_name: str = "custom") -> Scenario:
    """A scenario built in code: ``data`` has the sections and keys of a scenario file (``{"desired":
    {"distance": 0.5, ...}, ...}``), validated the same way; ``source`` names it in error messages.

    Raises:
        ScenarioError: every mistake at once, as for a file.
    """
    values = validate(dict(data), SCHEMA, source)
    top = values.pop("")
    return Scenario(top["name"] or default_name, top["description"], source, values)
