"""Scenario files (TOML): the taught pose, the initial pose, gains, camera, laser and run settings.

:data:`SCHEMA` declares every key once: its type, range, unit, default, the plants that honour it and its
documentation, from which docs/scenario-keys.md's table is rendered (:mod:`vs_lines.config.key_table`).
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from vs_lines import settings
from vs_lines.config.key_table import value_text
from vs_lines.config.schema import Key, check_plant, validate
from vs_lines.control.activation import SCHEDULE_FIELDS, ScheduleConfig
from vs_lines.control.estimates import trihedron_line_depths
from vs_lines.control.gains import GAIN, TIME_CONSTANT, Gains, time_constant_gains
from vs_lines.control.laws import BASELINE_FIELDS, BaselineConfig
from vs_lines.errors import CalibrationError, GeometryError, ScenarioError, VsLinesError
from vs_lines.geometry.calibration import CameraCalibration
from vs_lines.geometry.camera import camera_matrix
from vs_lines.geometry.se3 import inverse, look_at, make_pose, so3_exp
from vs_lines.geometry.vectors import Array, unit
from vs_lines.model.arm import ARMS, DEFAULT_ARM, model_file
from vs_lines.model.imaging import FIELDS as IMAGING
from vs_lines.model.imaging import PRESET, Imaging
from vs_lines.model.imaging import PRESETS as IMAGING_PRESETS
from vs_lines.model.resources import data_dir
from vs_lines.model.scenery import PRESET as SCENE_PRESET
from vs_lines.model.scenery import PRESET_VALUES as SCENE_PRESETS
from vs_lines.model.scenery import SCENE, SCENE_DOCS, SceneConfig, scene_preset
from vs_lines.plants import KINEMATIC, MUJOCO
from vs_lines.plants import plant as plant_entry
from vs_lines.validation import did_you_mean

T = TypeVar("T")
_SCHEDULE = ScheduleConfig()
_GAINS = Gains()
#: [camera] keys of a calibrated camera's intrinsics [px]: all four or none.
_PINHOLE_KEYS = ("fx", "fy", "cx", "cy")
_BASELINE = BaselineConfig()

def _by_preset(presets: Mapping[str, Mapping[str, Any]], key: str) -> str:
    """``key``'s value in each of ``presets``, as the keys' table shows it: ``ideal 0, industrial 2, harsh 5``."""
    return ", ".join(f"{name} {value_text(values[key])}" for name, values in presets.items())


#: Every [imaging] key's value in each preset (the ideal camera's where a preset leaves it).
_IMAGING_PRESETS = {name: {**{key: spec.default for key, spec in IMAGING.items()}, **values}
                    for name, values in IMAGING_PRESETS.items()}
#: What an [imaging] key that is left out takes.
_IMAGING_UNSET = "unset: the preset's ({})"


def _imaging(key: str, doc: str) -> Key:
    """The [imaging] ``key``: optional, the preset's value unless given."""
    return Key.of(IMAGING[key], f"{doc}; {_IMAGING_UNSET.format(_by_preset(_IMAGING_PRESETS, key))}",
                  default=None, optional=True)


#: [camera] fx, fy, cx, cy: what each is.
_PINHOLE_DOCS = {"fx": "focal length along x", "fy": "focal length along y", "cx": "principal point's x",
                 "cy": "principal point's y"}
_PINHOLE_TEXT = ("of a calibrated camera; all four of fx, fy, cx, cy or none (unset: the calibration's, else from "
                 "fovy); fx, fy > 0, (cx, cy) in the image")
_PINHOLE_RENDERED = (". Non-square pixels and an off-centre principal point included, the cell renders exactly "
                     "this camera (MuJoCo's focal and principal pixels), with [camera] distortion too (rendered wide "
                     "through a larger sensor of the same pixel pitch, then distorted), and the vision and laws use "
                     "it")

SCHEMA: dict[str, dict[str, Key]] = {
    "": {
        "name": Key("str", "", doc="scenario name; empty: the file's name"),
        "description": Key("str", "", doc="one line shown by `vs-lines scenarios`"),
    },
    "desired": {
        "distance": Key("float", None, 0.0, 10.0, True, unit="m", doc="camera centre to junction"),
        "view_direction": Key("vec3", None, doc="from the camera toward the junction, part frame"),
        "up": Key("vec3", None, doc="part-frame direction that appears up in the image (image y points opposite); "
                                    "not along view_direction"),
    },
    "initial": {
        "translation": Key("vec3", None, unit="m", doc="initial camera position in the desired camera frame"),
        "rotation_vector": Key("vec3", None, unit="rad",
                               doc="initial camera orientation in the desired camera frame"),
    },
    "control": {
        "mu_u": Key.of(GAIN, "rotation gain, eq (43)", default=_GAINS.mu_u),
        "mu_h": Key.of(GAIN, "translation gain, eq (49)", default=_GAINS.mu_h),
        "mu_l": Key.of(GAIN, "depth gain, eq (53)", default=_GAINS.mu_l),
        "time_constant": Key.of(TIME_CONSTANT, "instead of the gains: every law's nominal time constant τ at the "
                                "taught pose, for fair comparisons: μ_u = 1/(2τ) (eq 43: rotation decays at 2μ_u), "
                                "μ_h = 2/(τ Σ 1/h_i*) (eq 49: lateral rates μ_h Σ h̲_i h̲_iᵀ/h_i*), μ_l = 1/τ "
                                "(eq 53), and [baseline] gain = 1/τ; it replaces mu_u, mu_h, mu_l and [baseline] "
                                "gain", default=None, optional=True),
        "feature_filter": Key.of(settings.FEATURE_FILTER, "time constant τ_f of an exponential filter on every "
                                 "measured feature, for any law (vs_lines/loop/smoothing.py): y ← y + α (m − y), "
                                 "α = 1 − e^(−dt/τ_f), directions renormalised; the stop rule's floor is scaled to "
                                 "the filter's output for white noise, σ √(α/(2 − α)); for noisy cameras (its "
                                 "effect on every law: docs/comparison/report.md); 0: none", default=0.0),
        "required_accuracy_mm": Key("float", None, 0.0, 1e4, True, optional=True, unit="mm",
                                    doc="the run servoes until its stated translation bound (camera pose against "
                                        "the taught one, 95 %) is within this, else it ends accuracy_not_reached "
                                        "(exit 1); `--require-mm` (docs/accuracy.md); unset: no requirement"),
        "required_accuracy_deg": Key("float", None, 0.0, 180.0, True, optional=True, unit="deg",
                                     doc="the same for the stated rotation bound; `--require-deg`"),
        "activation": Key.of(SCHEDULE_FIELDS["mode"], "when translation acts (§3.2, §4.5)",
                             default=_SCHEDULE.mode.value),
        "translation_law": Key("choice", "trihedron", choices=("trihedron", "depth_weighted"),
                               doc="eq (49), or eq (47) with the desired depths (general line sets); the cell "
                                   "uses eq (49)"),
        "translation_threshold": Key("float", None, 0.0, None, True, optional=True,
                                     doc="orientation error Σ‖u−u*‖ that ends the rotation phase (T_Ω of eq 40); "
                                         f"unset: {_SCHEDULE.translation_threshold:g}, or 5 noise floors if more; "
                                         "set it to fix it"),
        "depth_threshold": Key("float", None, 0.0, None, True, optional=True,
                               doc="partial-pose error Σ‖u−u*‖ + Σ‖h−h*‖ that starts depth control; "
                                   f"unset: {_SCHEDULE.depth_threshold:g}, or 5 noise floors if more; set it to fix "
                                   "it"),
        "ramp_time": Key.of(SCHEDULE_FIELDS["ramp_time"], "duration of the `smooth` schedule's ramp",
                            default=_SCHEDULE.ramp_time),
    },
    "camera": {
        "fovy": Key.of(settings.FOVY_DEG, "vertical field of view"),
        "width": Key.of(settings.WIDTH_PX, "image width"),
        "height": Key.of(settings.HEIGHT_PX, "image height"),
        **{name: Key("float", None, None, None, optional=True, unit="px", doc=f"{what} {_PINHOLE_TEXT}"
                     + (_PINHOLE_RENDERED if name == "fx" else ""))
           for name, what in _PINHOLE_DOCS.items()},
        "distortion": Key("vec5", None, optional=True,
                          doc="the lens's distortion [k1, k2, p1, p2, k3], OpenCV's model: the same as [imaging] "
                              "distortion (set one of them); unset: [imaging] distortion, else the calibration's, "
                              "else the [imaging] preset's"),
        "calibration": Key("str", None, optional=True,
                           doc="a path to a YAML file (relative: to the scenario file's folder): what the vision "
                               "(K, distortion) and the robot (the camera's mount, when the file has "
                               "T_flange_camera) are told about the camera: an OpenCV FileStorage YAML "
                               "(camera_matrix, distortion_coefficients, image_width, image_height, optional "
                               "T_flange_camera 4×4 [m], as `vs-lines calibrate` writes it) or a ROS CameraInfo "
                               "YAML (distortion_model: plumb_bob); its image size must be width × height. The "
                               "simulated camera is the keys above where they are set, the file's where they are "
                               "not (docs/cell.md, *Your camera's calibration*); a missing, unreadable or malformed "
                               "file exits 2 naming the file and the node"),
        "mount_translation": Key("vec3", None, unit="m", optional=True,
                                 doc="the simulated camera's optical centre in the flange frame; unset: the "
                                     "calibration's, else [0, 0, 0.04]"),
        "mount_rotation_vector": Key("vec3", None, unit="rad", optional=True,
                                     doc="the simulated camera's orientation in the flange frame; unset: the "
                                         "calibration's, else the arm's: optical axis along the flange's z, image x "
                                         "along its x (turned 180° about z on the Panda)"),
        "unbounded": Key.of(settings.UNBOUNDED, doc="infinite image plane: lines never leave the view"),
        "min_visible_fraction": Key.of(settings.MIN_VISIBLE_FRACTION, "share of each edge that must stay in the "
                                       "image, else lost_features"),
    },
    "laser": {
        "enabled": Key("bool", True, doc="depth control from the laser spot (§4.2); without it the depth along u_l "
                                         "is free; the cell's laser is always on"),
        "baseline": Key.of(settings.LASER_BASELINE_M, "laser origin along the camera's +x axis (docs/realism.md, "
                           "*Depth from the laser*)"),
        "tilt_deg": Key.of(settings.LASER_TILT_DEG, "beam tilt about the camera's y axis, towards the optical axis"),
    },
    "baseline": {
        "gain": Key.of(BASELINE_FIELDS["gain"], "λ of the baseline laws (`--controller line-ibvs`, "
                       "`line-ibvs-laser`, `point-ibvs`, `pbvs`)", default=_BASELINE.gain),
        "interaction_at": Key.of(BASELINE_FIELDS["interaction_at"], "where the IBVS interaction matrices (and "
                                 "their depths) are taken: at the current, the desired or the mean features",
                                 default=_BASELINE.interaction_at),
    },
    "cell": {
        "render": Key.of(settings.RENDER, "render profile in the MuJoCo cell (docs/realism.md, *Render profiles*): "
                         "progressive one sample per pixel and frame at 8 sub-pixel offsets in turn, the frames "
                         "of a view held still averaged (8-sample anti-aliasing at a third of quality's render "
                         "time); quality 8× multisampling and shadows; fast one sample per pixel"),
        "render_ahead": Key.of(settings.RENDER_AHEAD, "draw each frame while the vision and the law work on the "
                               "last one (the second core): frames reach the vision one cycle later, as with "
                               "[imaging] latency_cycles + 1"),
        "driving": Key.of(settings.DRIVING, "joint velocities through velocity actuators and physics, or "
                          "integrated directly"),
        "max_steps": Key("int", 1500, 1, 1_000_000, doc="step budget in the cell (instead of [run] max_steps)"),
        "lost_cycles": Key("int", 0, 0, 100_000, doc="cycles a lost edge is waited for (arm held still, the "
                                                     "tracker re-detecting) before the run stops as lost_features"),
    },
    "part": {
        "plate_size": Key.of(settings.PLATE_SIZE_M, "side of the trihedron's plates (the seams' length), in both "
                             "simulators"),
        "position": Key("vec3", None, unit="m", optional=True,
                        doc="the part frame's origin (the junction) in the world, where the part really stands; "
                            "the taught and initial poses follow it; unset: the cell's, [0.95, 0.5, 0.1]"),
        "rotation_vector": Key("vec3", None, unit="rad", optional=True,
                               doc="the part frame's orientation in the world; unset: the cell's, [0, 0, π]"),
        "thickness": Key("float", None, 0.001, 0.05, unit="m", optional=True,
                         doc="the plates' thickness (set it here or in [scene], not both); unset: [scene] "
                             "plate_thickness (its preset's)"),
        "seam_sag_mm": Key("float", 0.0, 0.0, 20.0, unit="mm",
                           doc="the plates are bent so that each seam's far end sags by this (the seams curve; "
                               "docs/welding.md)"),
    },
    "robot": {
        "model": Key("str", DEFAULT_ARM, doc=f"the arm: {', '.join(ARMS)} (from example-robot-data) or a path to a "
                     ".urdf or an MJCF .xml file (docs/cell.md, *Another arm*); the MuJoCo scene and the Pinocchio "
                     "model are built from the same file; `--robot` on `run` overrides it"),
        "flange_frame": Key("str", "", doc="the frame the camera, laser and torch are mounted on: a link of the "
                            "URDF, a body or a site of the MJCF; empty: the named arm's (tool0 on a UR, "
                            "panda_hand_tcp on the Panda), tool0 for a path"),
        "velocity_limit": Key("floats", None, 0.0, None, True, unit="rad/s", optional=True,
                              doc="the joints' velocity limits, one for all or one per joint (the damped least "
                                  "squares scale a screw to keep within them); unset: the model file's: a URDF's "
                                  "`<limit velocity>`, an MJCF's velocity actuators' ctrlrange / gear; for an MJCF "
                                  "without them this key is required (the run exits 2 saying so)"),
        "base_position": Key("vec3", None, unit="m", optional=True,
                             doc="the URDF's root link (the MJCF's top body) in the world; unset: the origin, or, "
                                 "for an arm whose reach is too short for the default view (the UR3), moved toward "
                                 "the part until that view's camera is 70 % of its reach from the shoulder "
                                 "(`placed_base`)"),
        "base_rotation_vector": Key("vec3", (0.0, 0.0, 0.0), unit="rad",
                                    doc="the root link's orientation in the world"),
    },
    "run": {
        "dt": Key("float", 0.02, 0.0, 1.0, True, unit="s", doc="control period"),
        "max_steps": Key("int", 5000, 1, 10_000_000, doc="step budget (status max_steps beyond it)"),
        "tol_orientation": Key("float", None, 0.0, None, True, optional=True,
                               doc="converged when Σ‖u−u*‖ has settled within this (and the two below); unset: the "
                                   "noise floor"),
        "tol_image": Key("float", None, 0.0, None, True, optional=True,
                         doc="converged when Σ‖h−h*‖ has settled within this; unset: the noise floor"),
        "tol_laser_px": Key("float", None, 0.0, None, True, optional=True, unit="px",
                            doc="converged when |s−s*| has settled within this (when the law controls it and the "
                                "laser is enabled); unset: the noise floor"),
        "settle_steps": Key("int", 10, 1, 100_000, doc="the window of cycles over which the errors must have "
                                                       "settled (docs/cli.md, *Stop rules and laws*)"),
    },
    "imaging": {
        "preset": Key.of(PRESET, "the eye-in-hand camera's image formation in the cell: the ideal render, a good "
                         "machine-vision camera or a cheap one (vs_lines/model/imaging.py; docs/scenarios.md); each "
                         "key below overrides the preset's value"),
        "noise_sigma": _imaging("noise_sigma", "shot + read sensor noise, σ at mid-grey: variance σ²(¼ + ¾ s/128) "
                                "at signal s; fresh each frame, seeded by `--seed`"),
        "exposure": _imaging("exposure", "gain on the irradiance (0.6: under-exposed, > 1 saturates)"),
        "blur_sigma_px": _imaging("blur_sigma_px", "defocus: σ of a Gaussian blur"),
        "distortion": _imaging("distortion", "lens distortion [k1, k2, p1, p2, k3], OpenCV's model, the same as "
                               "[camera] distortion (set one of them); must be one-to-one over the image; the vision "
                               "undistorts with the same coefficients (with [camera] calibration's when given)"),
        "jpeg_quality": _imaging("jpeg_quality", "JPEG stream at this quality (0: uncompressed)"),
        "latency_cycles": _imaging("latency_cycles", "frames reach the vision this many control cycles after they "
                                   "were taken"),
    },
    "scene": {
        "preset": Key.of(SCENE_PRESET, "the cell around the part: the ideal cell, or a shop floor "
                         "(vs_lines/model/scenery.py; docs/realism.md, *Shop-floor scene*); the keys below "
                         "default to the preset's value"),
        **{name: Key.of(SCENE[name], f"{doc}; unset: the preset's ({_by_preset(SCENE_PRESETS, name)})",
                        default=None, optional=True) for name, doc in SCENE_DOCS.items()},
    },
}
#: The keys one plant alone honours ("*": the whole section), keyed by the registry's names
#: (:mod:`vs_lines.plants`); the others refuse them (given at a value other than the default) instead of
#: ignoring them.
ONLY_IN: dict[str, dict[str, tuple[str, ...]]] = {
    MUJOCO: {"cell": ("*",), "part": ("position", "rotation_vector", "thickness", "seam_sag_mm"), "robot": ("*",),
             "imaging": ("*",), "scene": ("*",), "camera": ("distortion", "mount_translation",
                                                            "mount_rotation_vector")},
    KINEMATIC: {"control": ("translation_law",), "laser": ("enabled",)},  # the cell: eq (49), its laser on
}

#: A taught view direction's smallest component (unit vector): below it a plate is seen nearly edge-on.
EDGE_ON = 0.05


def _honoured_only(schema: dict[str, dict[str, Key]], only_in: dict[str, dict[str, tuple[str, ...]]]) -> None:
    """Set each key of ``only_in`` as honoured by its one plant (a registered one)."""
    for plant, sections in only_in.items():
        plant_entry(plant)
        for section, keys in sections.items():
            for key in schema[section] if keys == ("*",) else keys:
                schema[section][key] = dataclasses.replace(schema[section][key], plants=(plant,))


_honoured_only(SCHEMA, ONLY_IN)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: ``values[section][key]`` with every default filled in."""

    name: str
    description: str
    source: str
    values: dict[str, dict[str, Any]]
    given: frozenset[tuple[str, str]] = frozenset()  #: the (section, key) pairs the file itself sets

    def check_plant(self, plant: str) -> None:
        """Refuse the keys this scenario sets that the simulator ``plant`` would ignore.

        Raises:
            ScenarioError: an unknown plant, or naming each key and the plants that honour it.
        """
        plant_entry(plant)
        check_plant(SCHEMA, self.values, self.given, plant, self.source)

    def desired_pose(self) -> Array:
        """T_part_camera* (4, 4): the camera at ``distance`` from the junction (part origin), looking along
        ``view_direction`` with ``up`` up in the image."""
        d = self.values["desired"]
        try:
            direction = unit(d["view_direction"], "view_direction")
            if np.min(np.abs(direction)) < EDGE_ON:
                raise GeometryError(f"view_direction {list(d['view_direction'])} sees a plate edge-on (its two edges "
                                    "on one image line): give every component a sign, e.g. [-1, -1, -1]")
            return look_at(-d["distance"] * direction, direction, d["up"])
        except (GeometryError, FloatingPointError) as exc:
            raise ScenarioError(f"{self.source}: [desired] {exc}") from None

    def initial_pose(self) -> Array:
        """T_part_camera(0) (4, 4) = T_part_camera* · T_desired_initial."""
        i = self.values["initial"]
        return self.desired_pose() @ make_pose(so3_exp(np.asarray(i["rotation_vector"])), i["translation"])

    @classmethod
    def load(cls, name_or_path: str | Path) -> Scenario:
        """A built-in scenario by name, or a TOML file (:func:`load_scenario`)."""
        return load_scenario(name_or_path)

    def replace(self, *, scene: str | None = None, imaging: str | None = None, robot: str | None = None,
                calibration: str | Path | None = None, require_mm: float | None = None,
                require_deg: float | None = None) -> Scenario:
        """This scenario with the command line's overrides: ``scene`` (``--scene``), ``imaging``
        (``--imaging``), ``robot`` (``--robot``), ``calibration`` (``--calibration``), ``require_mm`` and
        ``require_deg`` (``--require-mm``, ``--require-deg``); None leaves a key as the scenario sets it."""
        replaced = self.with_scene(scene).with_imaging(imaging).with_robot(robot).with_calibration(calibration)
        return replaced.with_requirement(require_mm, require_deg)

    def with_calibration(self, path: str | Path | None) -> Scenario:
        """This scenario with [camera] calibration = ``path`` (``--calibration``; relative to the working
        folder, not the scenario file's; None: unchanged)."""
        if path is None:
            return self
        camera = {**self.values["camera"], "calibration": str(Path(path).resolve())}
        return dataclasses.replace(self, values={**self.values, "camera": camera})

    def with_requirement(self, mm: float | None, deg: float | None) -> Scenario:
        """This scenario requiring ``mm`` [mm] and ``deg`` [deg] of stated accuracy where given (the command
        line's --require-mm, --require-deg), validated as the [control] keys are."""
        control = dict(self.values["control"])
        for key, value in (("required_accuracy_mm", mm), ("required_accuracy_deg", deg)):
            if value is not None:
                control[key] = SCHEMA["control"][key].check(value, f"--require-{key.rsplit('_', 1)[1]}")
        return dataclasses.replace(self, values={**self.values, "control": control})

    def scene(self) -> SceneConfig:
        """The [scene] of this scenario: its preset, with the keys the file sets itself."""
        values = dict(self.values["scene"])
        thickness = self.values["part"]["thickness"]
        if thickness is not None:
            if values["plate_thickness"] is not None:
                raise ScenarioError(f"{self.source}: [part] thickness and [scene] plate_thickness both set the "
                                    "plates' thickness: keep one")
            values["plate_thickness"] = thickness
        return self.build("scene", scene_preset, values.pop("preset"), **values)

    def with_scene(self, preset: str | None) -> Scenario:
        """This scenario with its [scene] preset replaced (``--scene``; None: unchanged); the keys the file sets
        itself stay set, the others follow the new preset."""
        if preset is None:
            return self
        SCENE_PRESET.check(preset, "--scene", ScenarioError)
        return dataclasses.replace(self, values={**self.values, "scene": {**self.values["scene"], "preset": preset}})

    def with_robot(self, model: str | None) -> Scenario:
        """This scenario with [robot] model = ``model`` (``--robot``; None: unchanged); its flange frame the
        named arm's unless the file sets one."""
        if model is None:
            return self
        self.build("robot", model_file, model, keys={"model": "--robot"})
        model = model if model in ARMS else str(Path(model).expanduser().resolve())  # from the working folder
        return dataclasses.replace(self, values={**self.values, "robot": {**self.values["robot"], "model": model}})

    def imaging(self, seed: int = 0) -> Imaging:
        """The camera's image formation: [imaging] preset with the keys the scenario sets, the noise seeded by
        ``seed``; a distortion that folds over inside the [camera]'s image is refused."""
        values, cam = self.values["imaging"], self.values["camera"]
        overrides = {key: values[key] for key in IMAGING} | {"distortion": self._distortion()}
        imaging = self.build("imaging", Imaging.from_preset, values["preset"], seed, **overrides)
        K = self.build("camera", camera_matrix, cam["fovy"], cam["width"], cam["height"], self.pinhole(),
                        keys={"fovy_deg": "[camera] fovy"})
        self.build("imaging", imaging.check_lens, K, cam["width"], cam["height"])
        return imaging

    def relative_path(self, path: str) -> Path:
        """A path the scenario names: a relative one from the scenario file's folder (``~`` expanded)."""
        named = Path(path).expanduser()
        if not named.is_absolute() and Path(self.source).is_file():
            return Path(self.source).parent / named
        return named

    def input_files(self) -> dict[str, Path]:
        """The files a run of this scenario reads (the scenario file, its [camera] calibration, its [robot]
        model when a path), so that no output is written over them."""
        files = {"the scenario file": Path(self.source)} if Path(self.source).is_file() else {}
        calibration, model = self.values["camera"]["calibration"], self.values["robot"]["model"]
        if calibration is not None:
            files["[camera] calibration"] = self.relative_path(calibration)
        if model not in ARMS:
            files["[robot] model"] = self.relative_path(model)
        return files

    def calibration(self) -> CameraCalibration | None:
        """[camera] calibration: the file read (a relative path from the scenario file's folder), or None.

        Raises:
            ScenarioError: the file is missing, unreadable or malformed (naming the file and the node), or is of
                another image size than the [camera]'s.
        """
        cam = self.values["camera"]
        if cam["calibration"] is None:
            return None
        from vs_lines.vision.calibration_file import read_calibration  # OpenCV: only for a calibration file

        path = self.relative_path(cam["calibration"])
        label = f"{self.source}: [camera] calibration = {cam['calibration']!r}"
        try:
            calibration = read_calibration(path)
        except CalibrationError as exc:
            raise ScenarioError(f"{label}: {exc}") from None
        if (calibration.width, calibration.height) != (cam["width"], cam["height"]):
            raise ScenarioError(f"{label}: it is of a {calibration.width}×{calibration.height} image, the [camera] "
                                f"is {cam['width']}×{cam['height']}: set [camera] width = {calibration.width} and "
                                f"height = {calibration.height}")
        return calibration

    def _distortion(self) -> tuple[float, ...] | None:
        """The simulated lens's distortion: [camera] or [imaging] distortion (one of them), else the
        calibration's, else None (the [imaging] preset's)."""
        given = self.values["camera"]["distortion"], self.values["imaging"]["distortion"]
        if None not in given:
            raise ScenarioError(f"{self.source}: [camera] distortion and [imaging] distortion are the same lens: "
                                "set only one of them")
        explicit = given[0] if given[0] is not None else given[1]
        if explicit is not None:
            return tuple(explicit)
        calibration = self.calibration()
        return calibration.distortion if calibration is not None else None

    def mount(self, arm_default: Array) -> Array:
        """T_flange_camera (4, 4) of the simulated camera: [camera] mount_translation and mount_rotation_vector,
        each else the calibration's, else the arm's default mount ``arm_default``."""
        cam, calibration = self.values["camera"], self.calibration()
        T = np.array(arm_default if calibration is None or calibration.T_flange_camera is None
                     else calibration.T_flange_camera)
        if cam["mount_translation"] is not None:
            T[:3, 3] = cam["mount_translation"]
        if cam["mount_rotation_vector"] is not None:
            T[:3, :3] = so3_exp(np.asarray(cam["mount_rotation_vector"]))
        return T

    def with_imaging(self, preset: str | None) -> Scenario:
        """This scenario with [imaging] preset = ``preset`` (``--imaging``; None: unchanged); the keys it sets
        itself still override it."""
        if preset is None:
            return self
        PRESET.check(preset, "--imaging", ScenarioError)
        imaging = {**self.values["imaging"], "preset": preset}
        return dataclasses.replace(self, values={**self.values, "imaging": imaging})

    def gains(self) -> Gains:
        """The law's gains: from [control] time_constant at the taught pose's depths, else μ_u, μ_h, μ_l."""
        c = self.values["control"]
        if c["time_constant"] is not None:
            depths = trihedron_line_depths(inverse(self.desired_pose()))
            return time_constant_gains(c["time_constant"], depths)
        return self.build("control", Gains, c["mu_u"], c["mu_h"], c["mu_l"])

    def baseline(self) -> BaselineConfig:
        """The baseline laws' settings ([baseline]; its gain 1/τ when [control] time_constant is set)."""
        c, base = self.values["control"], self.values["baseline"]
        gain = base["gain"] if c["time_constant"] is None else 1.0 / c["time_constant"]
        return self.build("baseline", BaselineConfig, gain, base["interaction_at"])

    def schedule(self, activation: str | None = None) -> ScheduleConfig:
        """The activation schedule of [control]; its latches keep their design defaults here, the loop raises
        them to the noise floor unless the scenario sets them (:meth:`stop_overrides`)."""
        c = self.values["control"]
        return self.build("control", ScheduleConfig, activation or c["activation"], ramp_time=c["ramp_time"],
                           keys={"mode": "[control] activation"})

    def pinhole(self) -> tuple[float, float, float, float] | None:
        """[camera] (fx, fy, cx, cy), else the calibration's, or None (from fovy); all four or none."""
        cam = self.values["camera"]
        given = [cam[name] for name in _PINHOLE_KEYS]
        if all(v is None for v in given):
            calibration = self.calibration()
            return calibration.pinhole if calibration is not None else None
        if any(v is None for v in given):
            missing = [n for n, v in zip(_PINHOLE_KEYS, given, strict=True) if v is None]
            raise ScenarioError(f"{self.source}: [camera] fx, fy, cx, cy come together: add {', '.join(missing)}")
        return tuple(float(v) for v in given)  # type: ignore[return-value]

    def build(self, section: str, factory: Callable[..., T], *args: Any, keys: Mapping[str, str] | None = None,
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
        raise ScenarioError(f"scenario {str(name_or_path)!r} is neither a built-in name nor a file"
                            + did_you_mean(str(name_or_path), builtin, "built in"))
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError(f"{path}: nested too deeply to be a scenario (arrays or tables within each other); "
                            f"a scenario nests at most {MAX_NESTING} levels") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot be read: {exc.strerror}") from None
    return scenario_from_dict(data, str(path), default_name=path.stem)


#: How deep a scenario's values may nest (a section, a table in it, a list, a list in it, ...).
MAX_NESTING = 8


def _check_nesting(data: Any, source: str) -> None:
    """Refuse values nested deeper than :data:`MAX_NESTING`, before anything walks them recursively.

    Raises:
        ScenarioError: naming ``source``.
    """
    level: list[Any] = [data]
    for _ in range(MAX_NESTING + 1):
        level = [item for value in level if isinstance(value, (dict, list, tuple))
                 for item in (value.values() if isinstance(value, dict) else value)]
        if not level:
            return
    raise ScenarioError(f"{source}: nested deeper than {MAX_NESTING} levels (arrays or tables within each other); "
                        "no scenario key takes such a value")


def scenario_from_dict(data: Mapping[str, Any], source: str = "<python>", default_name: str = "custom") -> Scenario:
    """A scenario built in code: ``data`` has the sections and keys of a scenario file (``{"desired":
    {"distance": 0.5, ...}, ...}``), validated the same way; ``source`` names it in error messages.

    Raises:
        ScenarioError: every mistake at once, as for a file.
    """
    _check_nesting(data, source)
    values = validate(dict(data), SCHEMA, source)
    top = values.pop("")
    given = frozenset((section, key) for section, table in data.items() if isinstance(table, dict) for key in table)
    return Scenario(top["name"] or default_name, top["description"], source, values, given)
