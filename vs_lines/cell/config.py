"""Configuration of the welding cell as frozen, validated dataclasses, and their construction from mappings.

Units: metres, degrees for user-facing angles (``fovy_deg``, ``tilt_deg``), radians in rotation vectors,
seconds. Frames are those of :mod:`vs_lines.model.arm`; the part frame is described in
``models/trihedron.xml``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from vs_lines import settings
from vs_lines.cell.board import Board
from vs_lines.cell.errors import CellError
from vs_lines.errors import VsLinesError
from vs_lines.geometry import so3_exp
from vs_lines.geometry.camera import camera_matrix
from vs_lines.geometry.vectors import Array
from vs_lines.model.arm import ArmRig
from vs_lines.model.scenery import SceneConfig, scene_preset
from vs_lines.validation import Spec, check_fields, invalid

#: Camera centre to junction of the default view (``vs-lines snapshot``), which must be within reach [m].
DEFAULT_VIEW_DISTANCE = 0.55
#: Share of the arm's reach from its shoulder at most at which :func:`placed_base` puts the default view's camera.
PLACEMENT_SHARE = 0.7
DRIVINGS = settings.DRIVING.choices

_VECTOR = {"position": Spec("vec3", unit="m"), "rotation_vector": Spec("vec3", unit="rad")}
#: The largest seam sag the bent plates model [m] (a bend, not a fold: the field of :mod:`vs_lines.cell.seams`).
SEAM_SAG_M = Spec("float", 0.0, 0.0, 0.02, unit="m")
_LASER = {"baseline_m": settings.LASER_BASELINE_M, "tilt_deg": settings.LASER_TILT_DEG,
          "spot_radius_m": settings.LASER_SPOT_RADIUS_M}
_CELL = {"driving": settings.DRIVING, "timestep": settings.TIMESTEP_S}


@dataclass(frozen=True)
class CameraConfig:
    """The eye-in-hand camera: vertical field of view [deg] and resolution [px] (ranges: :mod:`vs_lines.settings`)."""

    fovy_deg: float = settings.FOVY_DEG.default
    width: int = settings.WIDTH_PX.default
    height: int = settings.HEIGHT_PX.default
    pinhole: tuple[float, float, float, float] | None = None  #: (fx, fy, cx, cy) [px]: replaces fovy

    def __post_init__(self) -> None:
        check_fields(self, settings.CAMERA, CellError)
        try:  # the pinhole's checks are the geometry's; the cell reports them as its own
            camera_matrix(self.fovy_deg, self.width, self.height, self.pinhole)
        except VsLinesError as exc:
            raise CellError(str(exc)) from None

    @property
    def K(self) -> Array:
        """Intrinsics (3, 3) [px] the renderer reproduces (:func:`vs_lines.geometry.camera.camera_matrix`)."""
        return camera_matrix(self.fovy_deg, self.width, self.height, self.pinhole)


@dataclass(frozen=True)
class LaserConfig:
    """The laser pointer, rigid on the camera: it starts ``baseline_m`` along the camera's +x axis and is
    tilted by ``tilt_deg`` about the camera's y axis towards the optical axis (crossing it at a depth of
    baseline / tan(tilt)); the spot marker is a sphere of radius ``spot_radius_m`` [m]."""

    baseline_m: float = settings.LASER_BASELINE_M.default
    tilt_deg: float = settings.LASER_TILT_DEG.default
    spot_radius_m: float = settings.LASER_SPOT_RADIUS_M.default

    def __post_init__(self) -> None:
        check_fields(self, _LASER, CellError)


@dataclass(frozen=True)
class PartConfig:
    """Pose of the trihedron's part frame (junction at its origin) in the world: position [m], rotation vector
    [rad].

    The default faces the concave corner towards the arm, far enough out that the camera's views of it (the
    taught views, 0.5–0.6 m from the junction along (−1, −1, −1), and sweep starts up to 0.3 m and 60° from
    them) keep the UR5's wrist away from its shoulder singularity (the wrist over the base's axis), near which
    the arm folds with its upper arm in front of the camera. At the complex scenario's taught view the wrist is
    0.46 m from the singular plane (0.20 m at the former (0.70, 0.50, 0.10), where sweep starts came within a
    few millimetres and the arm hid the junction); the arm stays behind the camera, out of its image
    (``tests/test_cell_occlusion.py``). The junction is farther than the arm's reach: the camera looks at it
    from a distance."""

    position: Array = field(default_factory=lambda: np.array([0.95, 0.50, 0.10]))
    rotation_vector: Array = field(default_factory=lambda: np.array([0.0, 0.0, math.pi]))
    seam_sag_m: float = 0.0  #: [m] the plates' bend drops each seam's far end by this (:mod:`vs_lines.cell.seams`)
    #: [m] side of the plates, the seams' length (the thickness: [scene])
    plate_size: float = settings.PLATE_SIZE_M.default

    def __post_init__(self) -> None:
        check_fields(self, {**_VECTOR, "seam_sag_m": SEAM_SAG_M, "plate_size": settings.PLATE_SIZE_M}, CellError)

    @property
    def T_world_part(self) -> Array:
        """(4, 4) pose of the part frame in the world."""
        T = np.eye(4)
        T[:3, :3] = so3_exp(self.rotation_vector)
        T[:3, 3] = self.position
        return T


@dataclass(frozen=True)
class CellConfig:
    """The whole cell.

    Attributes:
        camera, laser, part: see their classes.
        rig: base pose of the arm and camera mount (shared with the Pinocchio model).
        scene: what surrounds the part (:mod:`vs_lines.model.scenery`): the clean cell, or a shop floor.
        driving: ``physics`` (actuators, mj_step) or ``kinematic`` (joint positions integrated directly).
        timestep: physics time step [s].
        offscreen: (width, height) of the offscreen framebuffer [px]; every rendered image must fit in it.
        board: a calibration target in the cell (:mod:`vs_lines.cell.board`), or None.
    """

    camera: CameraConfig = field(default_factory=CameraConfig)
    laser: LaserConfig = field(default_factory=LaserConfig)
    part: PartConfig = field(default_factory=PartConfig)
    rig: ArmRig = field(default_factory=ArmRig)
    scene: SceneConfig = field(default_factory=SceneConfig)
    driving: Literal["physics", "kinematic"] = settings.DRIVING.default
    timestep: float = settings.TIMESTEP_S.default
    offscreen: tuple[int, int] = (640, 480)
    board: Board | None = None

    def __post_init__(self) -> None:
        check_fields(self, _CELL, CellError)
        if not (isinstance(self.offscreen, tuple) and len(self.offscreen) == 2):
            raise invalid(CellError, "offscreen", self.offscreen, "(width, height) [px]")
        width = settings.WIDTH_PX.check(self.offscreen[0], "offscreen width", CellError)
        height = settings.HEIGHT_PX.check(self.offscreen[1], "offscreen height", CellError)
        if self.camera.width > width or self.camera.height > height:
            raise CellError(
                f"camera resolution {self.camera.width}×{self.camera.height} exceeds the offscreen buffer "
                f"{width}×{height}: reduce camera.width/height to at most {width}×{height} or enlarge "
                f"offscreen to at least ({self.camera.width}, {self.camera.height})")
        self._check_reach()

    def _check_reach(self) -> None:
        """The camera of the default view (``DEFAULT_VIEW_DISTANCE`` from the junction along the part's
        (−1, −1, −1)) must be within the arm's reach: the junction itself need not be, the camera looks at it
        from a distance. (Whether a scenario's own views are reachable is checked when it is taught.)"""
        T_base_world = np.linalg.inv(self.rig.T_world_base)
        eye = T_base_world[:3, :3] @ default_view_eye(self.part.T_world_part) + T_base_world[:3, 3]
        distance = float(np.linalg.norm(eye - [0.0, 0.0, self.rig.shoulder_height_m]))
        if distance > self.rig.reach_m:
            raise CellError(f"part.position {self.part.position.tolist()} m puts the camera of the default view "
                            f"({DEFAULT_VIEW_DISTANCE} m from the junction along the part's (−1, −1, −1)) "
                            f"{distance:.3f} m from the {self.rig.name} shoulder; it must be within "
                            f"{self.rig.reach_m:.3f} m (the arm's reach): move the part closer to the arm")


def default_view_eye(T_world_part: Array) -> Array:
    """(3,) the camera centre of the default view in the world [m]: ``DEFAULT_VIEW_DISTANCE`` from the junction
    along the part's (1, 1, 1)."""
    return T_world_part[:3, :3] @ (np.ones(3) * DEFAULT_VIEW_DISTANCE / math.sqrt(3)) + T_world_part[:3, 3]


def placed_base(rig: ArmRig, T_world_part: Array) -> Array:
    """T_world_base (4, 4) of ``rig``'s arm in front of the part, derived from its reach: where ``rig`` puts it
    (the world origin by default, the UR5's place) when the default view's camera is within ``PLACEMENT_SHARE``
    of the reach from the shoulder; otherwise moved on the floor, its orientation kept, along the horizontal
    line toward that camera until it is. A short arm (the UR3) so stands closer to the part; the UR5, UR10 and
    Panda stay at the origin."""
    T = np.array(rig.T_world_base)
    limit = PLACEMENT_SHARE * rig.reach_m
    w = default_view_eye(T_world_part) - T[:3, :3] @ [0.0, 0.0, rig.shoulder_height_m] - T[:3, 3]  # [m]
    direction = np.array([w[0], w[1], 0.0]) / max(float(np.hypot(w[0], w[1])), 1e-12)
    along = float(w @ direction)
    room = along**2 - float(w @ w) + limit**2
    if float(np.linalg.norm(w)) <= limit or room < 0:  # close enough, or too high above the base to help
        return T
    T[:3, 3] += (along - math.sqrt(room)) * direction
    return T


_SECTIONS = {"camera": CameraConfig, "laser": LaserConfig, "part": PartConfig}


def _build(cls: type, section: str, values: Mapping[str, Any]) -> Any:
    if not isinstance(values, Mapping):
        raise CellError(f"[{section}] must be a table of keys, got {values!r}")
    valid = [f.name for f in dataclasses.fields(cls)]
    for key in values:
        if key not in valid:
            raise CellError(f"unknown key {key!r} in [{section}]; valid keys: {', '.join(valid)}")
    try:
        return cls(**values)
    except CellError as exc:
        raise CellError(f"[{section}] {exc}") from None


def _scene(values: Mapping[str, Any]) -> SceneConfig:
    """The [scene] table: a preset (default clean) and the keys that change it."""
    if not isinstance(values, Mapping):
        raise CellError(f"[scene] must be a table of keys, got {values!r}")
    others = {key: value for key, value in values.items() if key != "preset"}
    try:
        return scene_preset(values.get("preset", "clean"), **others)
    except VsLinesError as exc:
        raise CellError(f"[scene] {exc}") from None


_POSE_SECTIONS = {"mount": "T_flange_camera", "base": "T_world_base"}


def _pose_section(section: str, values: Mapping[str, Any], default: Array) -> Array:
    """A 4×4 pose from a table {position [m], rotation_vector [rad]}; missing keys keep ``default``'s."""
    if not isinstance(values, Mapping):
        raise CellError(f"[{section}] must be a table of keys, got {values!r}")
    for key in values:
        if key not in ("position", "rotation_vector"):
            raise CellError(f"unknown key {key!r} in [{section}]; valid keys: position, rotation_vector")
    T = np.array(default, dtype=float)
    if "position" in values:
        T[:3, 3] = _VECTOR["position"].check(values["position"], f"[{section}] position", CellError)
    if "rotation_vector" in values:
        rotation_vector = _VECTOR["rotation_vector"].check(values["rotation_vector"], f"[{section}] rotation_vector",
                                                           CellError)
        T[:3, :3] = so3_exp(rotation_vector)
    return T


def cell_config_from_mapping(values: Mapping[str, Any]) -> CellConfig:
    """A :class:`CellConfig` from nested tables (e.g. parsed TOML).

    Sections ``camera``, ``laser``, ``part`` (the dataclasses' fields), ``scene`` ({preset, and the keys of
    :data:`vs_lines.model.scenery.SCENE`}), ``mount`` (camera in the flange frame) and ``base`` (arm base in the
    world), both {position [m], rotation_vector [rad]}; top-level ``driving``,
    ``timestep``, ``offscreen``. Unknown keys raise :class:`CellError` listing the valid ones.
    """
    top = ("driving", "timestep", "offscreen")
    kwargs: dict[str, Any] = {}
    rig = ArmRig()
    poses = {"T_flange_camera": rig.T_flange_camera, "T_world_base": rig.T_world_base}
    for key, value in values.items():
        if key in _SECTIONS:
            kwargs[key] = _build(_SECTIONS[key], key, value)
        elif key == "scene":
            kwargs[key] = _scene(value)
        elif key in _POSE_SECTIONS:
            poses[_POSE_SECTIONS[key]] = _pose_section(key, value, poses[_POSE_SECTIONS[key]])
        elif key in top:
            kwargs[key] = tuple(value) if key == "offscreen" else value
        else:
            raise CellError(f"unknown key {key!r} in the cell configuration; valid keys: "
                            f"{', '.join(list(_SECTIONS) + ['scene'] + list(_POSE_SECTIONS) + list(top))}")
    rig = ArmRig(T_world_base=poses["T_world_base"], T_flange_camera=poses["T_flange_camera"])
    return CellConfig(rig=rig, **kwargs)
