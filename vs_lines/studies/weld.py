"""Welding the trihedron's seams in the cell (``vs-lines weld``): reach the junction as ``vs-lines run`` does,
then weld each seam in turn from the images, or play the nominal (CAD) seams back for comparison.

Phases, per seam k (x, y, z): from the part pose the reach phase measured (the camera at the taught view of the
part where it stands, :mod:`vs_lines.plants.cell_run`), the seam model starts at the junction along the seam's
measured direction; the arm drives (joint space, physics) to the taught weld pose above the seam's start, then
onto it; the one loop (:func:`vs_lines.loop.loop.run_loop`) holds the torch on the seam with the arc off
(``HOLD_CYCLES``), then welds: the seam-following law at the commanded speed, the seam measured ahead by
:class:`vs_lines.plants.weld_plant.SeamPlant`, for the seam's length over the speed (the loop's step budget:
``max_steps`` is "welded to the end"); then it lifts along the bisector. A lost seam ends the weld there (status
``lost_features``, the torch stopped) and the seams after it are not welded.

Ground truth (for the summary only): the torch tip and axis from MuJoCo each welding cycle against the true,
possibly sagging, seam (:mod:`vs_lines.cell.seams`).

The part stands at the welding station (``WELD_STATION``) unless the scenario's ``[part] position`` says
otherwise: the torch tip must reach the junction, which the cell's default part pose keeps beyond the UR5's
reach (its camera looks at the junction from half a metre away).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.seams import SEAM_NAMES, bisectors, seam_errors
from vs_lines.cell.torch import T_camera_tcp
from vs_lines.config.scenario import Scenario
from vs_lines.control.laws import LawContext
from vs_lines.control.measurement import Measurement, unmeasured
from vs_lines.control.seam import WeldGeometry, beam_hit, camera_on_seam, plate_normals, weld_geometry
from vs_lines.errors import RecordingError, ScenarioError
from vs_lines.geometry.camera import project
from vs_lines.geometry.features import LineFeatures
from vs_lines.geometry.laser import laser_beam
from vs_lines.geometry.se3 import inverse, make_pose, so3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.loop.floor import Tolerances
from vs_lines.loop.loop import LoopSettings, LoopStep, run_loop
from vs_lines.loop.run import RunRequest
from vs_lines.loop.setups import cell_config, cell_loop
from vs_lines.plants import MUJOCO, cell_run
from vs_lines.plants.cell_loop import CellLoopConfig
from vs_lines.plants.weld_plant import SeamModel, SeamPlant, seam_law
from vs_lines.record.viewing import Viewing
from vs_lines.status import NOT_WELDED, WELDED
from vs_lines.validation import Spec, check_fields
from vs_lines.vision.seam import SeamTracker

#: [m] the part's position at the welding station (world), where the torch reaches all three seams.
WELD_STATION = (0.80, 0.45, 0.05)
#: Cycles the torch is held on the seam, arc off, before it travels (it settles after the drive there).
HOLD_CYCLES = 75
#: [s] the travel speed ramps up over this (the speed error is measured after it).
RAMP_S = 0.5
#: Seams' errors are counted from the first cycle at speed; the tolerance below which the loop never settles.
_NEVER = Tolerances(orientation=1e-300, image=1e-300, laser_px=1e-300)
_MAX_JOINT_SPEED = 0.6  #: [rad/s] of the drives between seams
_STILL_GAIN = 8.0  #: [1/s] of the joint-space settling at the end of a drive

WELD_FIELDS = {
    "speed_m_s": Spec("float", 0.01, 0.0, 0.2, open_low=True, unit="m/s"),
    "ctwd_m": Spec("float", 0.015, 0.005, 0.03, unit="m"),
    "travel_angle_deg": Spec("float", 0.0, -30.0, 30.0, unit="deg"),
    "roll_deg": Spec("float", 30.0, -90.0, 90.0, unit="deg"),
    "start_m": Spec("float", 0.015, 0.0, 0.2, unit="m"),
    "end_margin_m": Spec("float", 0.01, 0.0, 0.2, unit="m"),
    "lift_m": Spec("float", 0.05, 0.0, 0.2, unit="m"),
    "playback": Spec("choice", "vision", choices=("vision", "cad")),
}


@dataclass(frozen=True)
class WeldSettings:
    """How to weld: travel speed, the contact-tip-to-work distance, the taught travel angle (push > 0; the work
    angle is the bisector's), the camera's roll about the torch (where the seam and the spot fall in the
    image), where each weld starts and stops short of the seam's end, the lift between seams, which seams, and
    ``playback`` ``vision`` (from the images) or ``cad`` (the nominal seams, no vision)."""

    speed_m_s: float = 0.01
    ctwd_m: float = 0.015
    travel_angle_deg: float = 0.0
    roll_deg: float = 30.0
    start_m: float = 0.015
    end_margin_m: float = 0.01
    lift_m: float = 0.05
    seams: tuple[str, ...] = SEAM_NAMES
    playback: str = "vision"
    part_offset: tuple[float, float] = (0.0, 0.0)  #: [m], [deg]: the part stands off its nominal pose by this

    def __post_init__(self) -> None:
        check_fields(self, WELD_FIELDS, ScenarioError)
        unknown = [s for s in self.seams if s not in SEAM_NAMES]
        if unknown or not self.seams:
            raise ScenarioError(f"--seams {','.join(self.seams)}: choose among {', '.join(SEAM_NAMES)} "
                                "(comma-separated)")
        metres, degrees = self.part_offset
        if not (abs(metres) <= 0.2 and abs(degrees) <= 30.0):
            raise ScenarioError(f"--placement-error {metres},{degrees}: the part may stand at most 0.2 m and 30° off "
                                "its nominal pose (the taught view must still see it)")

    def geometry(self) -> WeldGeometry:
        """The taught weld in the camera frame (the shop torch's tip and axis)."""
        T = T_camera_tcp()
        return weld_geometry(T[:3, 3], T[:3, 2], self.ctwd_m, math.radians(self.travel_angle_deg),
                             math.radians(self.roll_deg))


def weld_cell_config(scenario: Scenario) -> vc.CellConfig:
    """The scenario's cell with the torch on the flange and the part at the welding station (unless the
    scenario places it)."""
    config = cell_config(scenario)
    part = config.part
    if scenario.values["part"]["position"] is None:
        part = dataclasses.replace(part, position=np.array(WELD_STATION))
    return dataclasses.replace(config, part=part, scene=dataclasses.replace(config.scene, torch=True))


def part_offset(offset: tuple[float, float], T_world_part: Array) -> Array:
    """T_part_placed (4, 4): the part shifted by ``offset[0]`` [m] in its table's plane along (1, −1)/√2 of the
    part frame (across the view) and turned by ``offset[1]`` [deg] about the vertical (its floor plate stays on
    the table, as the sweep's placement error)."""
    metres, degrees = offset
    up = T_world_part[2, :3]  # the world's vertical in the part frame
    across = np.array([1.0, -1.0, 0.0]) / math.sqrt(2.0)
    across -= (across @ up) * up
    across /= np.linalg.norm(across)
    return make_pose(so3_exp(math.radians(degrees) * up), metres * across)


class SeamWeld(NamedTuple):
    """One seam's weld: status, message, the loop's steps, and the truth samples (time [s], tip (n, 3) and
    axis (n, 3), world) of the welding cycles."""

    name: str
    status: str
    message: str
    steps: int
    time: Array
    tips: Array
    axes: Array
    path: Array  #: (m, 3) the seam as measured (or played back), world [m]


def drive_to(session: cell_run.CellSession, T_world_camera: Array, dt: float) -> None:
    """Drive the arm (physics, joint velocities) to the camera pose ``T_world_camera``: a straight line in joint
    space at up to ``_MAX_JOINT_SPEED``, then a joint-space settling that removes the servos' lag."""
    q0 = vc.joint_positions(session.cell)
    goal = vr.solve_ik(session.robot, T_world_camera, q0)
    cycles = max(1, math.ceil(float(np.max(np.abs(goal - q0))) / (_MAX_JOINT_SPEED * dt)))
    for _ in range(cycles):
        vc.apply_joint_velocity(session.cell, (goal - q0) / (cycles * dt), dt)
    for _ in range(round(1.0 / dt)):
        vc.apply_joint_velocity(session.cell, _STILL_GAIN * (goal - vc.joint_positions(session.cell)), dt)
    session.camera.flush()


def _desired(weld: WeldGeometry) -> Measurement:
    """The taught seam features: the image line of the seam through the contact point along t (h̲ = X₀ × t,
    eq 16) and its direction t."""
    h = np.cross(weld.contact, weld.travel)
    h /= np.linalg.norm(h)
    features = LineFeatures(h[None, None], weld.travel[None, None], np.full((1, 3), np.nan), np.full(1, np.nan))
    return Measurement(features, np.full((1, 2), np.nan), **unmeasured(1, 1))


def _tracker(session: cell_run.CellSession, weld: WeldGeometry, spot: Array) -> SeamTracker:
    """The seam tracker's stretch: the taught seam 35 mm either side of ``spot`` (3,), where the laser lights it
    (camera frame [m]), and the spot there, in pixels."""
    along = (spot - weld.contact) @ weld.travel
    ends = weld.contact + np.outer([along - 0.035, along + 0.035], weld.travel)
    K = vc.camera_intrinsics(session.cell)
    return SeamTracker(K, project(K, ends), project(K, spot[None])[0])


def weld_seam(session: cell_run.CellSession, loop: CellLoopConfig, settings: WeldSettings, k: int,
              T_world_part: Array, on_step: Callable[[LoopStep], None] | None = None) -> SeamWeld:
    """Weld seam ``k`` of the part believed at ``T_world_part`` (measured, or nominal for a playback)."""
    weld = settings.geometry()
    name = SEAM_NAMES[k]
    direction = T_world_part[:3, k]
    bisector = T_world_part[:3, :3] @ bisectors()[k]
    start = T_world_part[:3, 3] + settings.start_m * direction
    T_start = camera_on_seam(start, direction, bisector, weld)
    laser = laser_beam(session.cell.config.laser.baseline_m, session.cell.config.laser.tilt_deg)
    plate, spot = beam_hit(weld, *laser)
    lit = T_start[:3, :3] @ plate_normals(weld)[plate]
    model = SeamModel(T_world_part[:3, 3], direction, bisector, session.cell.config.part.plate_size, lit)
    dt = loop.dt
    drive_to(session, camera_on_seam(start + settings.lift_m * bisector, direction, bisector, weld), dt)
    drive_to(session, T_start, dt)
    tracker = None
    if settings.playback == "vision":
        tracker = _tracker(session, weld, spot)
        tracker.start(session.camera.frame())
    plant = SeamPlant(session.cell, session.robot, session.camera, loop, weld, model, tracker, name)
    context = LawContext(loop.gains, loop.baseline, 1.0)
    desired = _desired(weld)
    hold = LoopSettings(context, loop.schedule, _NEVER, dt, HOLD_CYCLES, False, loop.lost_cycles, loop.min_scale,
                        loop.unreachable_steps)
    result = run_loop(plant, seam_law(weld, 0.0), desired, hold)
    samples: list[tuple[float, Array, Array]] = []
    status, message, steps = str(result.status[0]), str(result.message[0]), int(result.steps[0])
    if status == "max_steps":
        travel = model.length - settings.start_m - settings.end_margin_m
        ramp = max(1, round(RAMP_S / dt))
        budget = max(1, round(travel / (settings.speed_m_s * dt) + ramp / 2))
        welding = dataclasses.replace(hold, max_steps=budget)

        def truth(step: LoopStep) -> None:
            if step.screw.any():
                T = vc.camera_pose(session.cell) @ T_camera_tcp()
                samples.append((step.time, T[:3, 3].copy(), T[:3, 2].copy()))
            if on_step is not None:
                on_step(step)

        result = run_loop(plant, seam_law(weld, settings.speed_m_s, ramp_cycles=ramp), desired, welding,
                          on_step=truth)
        status, message, steps = str(result.status[0]), str(result.message[0]), int(result.steps[0])
        status = WELDED if status == "max_steps" else status
        message = "" if status == WELDED else message
    lift = vr.camera_pose(session.robot, vc.joint_positions(session.cell))
    lift[:3, 3] += settings.lift_m * bisector
    drive_to(session, lift, dt)
    time = np.array([sample[0] for sample in samples])
    tips, axes = (np.array([sample[i] for sample in samples]).reshape(-1, 3) for i in (1, 2))
    return SeamWeld(name, status, message, steps, time, tips, axes, np.array(plant.path))


def seam_summary(weld: SeamWeld, settings: WeldSettings, T_world_part_true: Array, sag_m: float,
                 length_m: float = vc.EDGE_LENGTH) -> dict[str, Any]:
    """The summary's entry for one seam: errors of the welding cycles against the true seam [mm, %, deg]."""
    entry: dict[str, Any] = {"seam": weld.name, "status": weld.status, "message": weld.message, "steps": weld.steps}
    if len(weld.time) < 2:
        return entry | {"length_m": 0.0}
    k = SEAM_NAMES.index(weld.name)
    errors = seam_errors(T_world_part_true, k, sag_m, length_m, weld.tips, weld.axes, settings.ctwd_m,
                         math.radians(settings.travel_angle_deg))
    size = np.hypot(errors.lateral, errors.standoff)
    length = float(errors.s[-1] - errors.s[0])
    travelling = weld.time >= weld.time[0] + RAMP_S
    if travelling.sum() < 2:
        travelling[:] = True
    speed = float(np.polyfit(weld.time[travelling], errors.s[travelling], 1)[0])  # [m/s] after the ramp

    def rms(values: Array) -> float:
        return round(float(np.sqrt(np.mean(values**2))) * 1e3, 4)

    def peak(values: Array) -> float:
        return round(float(np.max(np.abs(values))) * 1e3, 4)

    return entry | {
        "length_m": round(length, 5), "rms_error_mm": rms(size), "max_error_mm": peak(size),
        "speed_error_pct": round(100.0 * (speed - settings.speed_m_s) / settings.speed_m_s, 3),
        "rms_lateral_mm": rms(errors.lateral), "max_lateral_mm": peak(errors.lateral),
        "rms_standoff_mm": rms(errors.standoff), "max_standoff_mm": peak(errors.standoff),
        "angle_error_deg": round(math.degrees(float(np.sqrt(np.mean(errors.angle**2)))), 4),
        "max_angle_error_deg": round(math.degrees(float(np.max(errors.angle))), 4),
    }


def weld_part(session: cell_run.CellSession, loop: CellLoopConfig, settings: WeldSettings, T_world_part: Array,
              on_step: Callable[[LoopStep], None] | None = None) -> list[SeamWeld]:
    """Weld the chosen seams of the part believed at ``T_world_part`` in turn; a seam that does not end welded
    stops the weld (the others are not welded)."""
    welds = []
    for name in settings.seams:
        weld = weld_seam(session, loop, settings, SEAM_NAMES.index(name), T_world_part, on_step)
        welds.append(weld)
        if weld.status != WELDED:
            break
    return welds


def measured_part_pose(session: cell_run.CellSession, T_part_desired: Array) -> Array:
    """T_world_part (4, 4) as the reach phase measured it: the camera converged to the taught view of the part
    where it stands, so the part is the camera's pose (forward kinematics) times the taught view's inverse."""
    return vr.camera_pose(session.robot, vc.joint_positions(session.cell)) @ inverse(T_part_desired)


class WeldRun(NamedTuple):
    """A whole weld: its summary, each seam's weld, where the part really stood and its sag [m]."""

    summary: dict[str, Any]
    welds: list[SeamWeld]
    T_world_part: Array
    sag_m: float
    settings: WeldSettings
    plate_size: float  #: [m] the seams' length


def run_weld(scenario: Scenario, settings: WeldSettings, request: RunRequest,
             on_step: Callable[[LoopStep], None] | None = None) -> WeldRun:
    """Teach the scenario's view of the part at its nominal pose, move the part by ``settings.part_offset``
    (unknown to the robot), reach the junction from the scenario's initial pose, then weld (or play back) the
    seams. Its summary is the reach phase's (as ``vs-lines run``'s) with ``weld``, ``seams`` and ``welded``
    (every chosen seam welded) added. ``request`` holds the reach phase's law and overrides and where the
    recording goes (written once the summary is: a failed one carries it, :class:`RecordingError`)."""
    from vs_lines.loop.run_cell import cell_summary  # the reach phase's summary, as `vs-lines run` writes it

    scenario.check_plant(MUJOCO)
    loop = cell_loop(scenario, request.activation, request.max_steps, request.render, request.controller,
                     request.seed)
    config = weld_cell_config(scenario)
    session = cell_run.open_session(config, loop.profile, loop.imaging, loop.calibration, loop.render_ahead)
    try:
        T_nominal = config.part.T_world_part
        teaching = cell_run.teach(session, T_nominal @ scenario.desired_pose())
        T_true = T_nominal @ part_offset(settings.part_offset, T_nominal)
        vc.move_part(session.cell, T_true)
        result = cell_run.servo(session, loop, teaching, T_nominal @ scenario.initial_pose(),
                                T_part_desired=scenario.desired_pose())
        welds: list[SeamWeld] = []
        if result.status == "converged":
            believed = measured_part_pose(session, scenario.desired_pose()) if settings.playback == "vision" \
                else T_nominal
            welds = weld_part(session, loop, settings, believed, on_step)
    finally:
        session.renderer.close()
    summary = cell_summary(scenario, loop, cell_run.CellRun(result, teaching, config))
    sag = config.part.seam_sag_m
    done = {w.name for w in welds}
    skipped = [{"seam": name, "status": NOT_WELDED, "message": "an earlier seam or the reach did not succeed"}
               for name in settings.seams if name not in done]
    summary["weld"] = {"playback": settings.playback, "speed_mm_s": settings.speed_m_s * 1e3,
                       "part_offset_m_deg": list(settings.part_offset), "seam_sag_mm": sag * 1e3,
                       "part_position": [round(float(v), 4) for v in T_nominal[:3, 3]]}
    summary["seams"] = [seam_summary(w, settings, T_true, sag, config.part.plate_size) for w in welds] + skipped
    summary["welded"] = all(s["status"] == WELDED for s in summary["seams"])
    run = WeldRun(summary, welds, T_true, sag, settings, config.part.plate_size)
    if request.record is not None:
        _record(request.record, run, config.camera)
    return run


def _record(target: Path | Viewing, run: WeldRun, camera: vc.CameraConfig) -> None:
    """Record the weld; a recording that fails carries the weld's summary (the caller still writes it)."""
    from vs_lines.studies.weld_recording import record_weld  # rerun: only when recording

    try:
        record_weld(target, run, camera.K, camera.width, camera.height)
    except RecordingError as error:
        error.summary = run.summary
        raise
