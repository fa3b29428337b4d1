"""The closed loop in the MuJoCo welding cell, from rendered images only.

One cycle: render the eye-in-hand image → vision (track the three edges, the junction, the laser spot) →
features → the paper's law → camera screw → damped least squares → q̇ → physics for one control period.

Teaching by showing (§4.6, "bring back the camera to a prerecorded position"): at the taught pose the desired
features are measured by the same pipeline; a short known motion along the junction's view line records the
laser spots (the laser's image line, Remark 3) and identifies k (eq 51).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.arm import READY_Q
from vs_lines.control.activation import activation_weights, initial_schedule, update_schedule
from vs_lines.control.depth import identify_depth_gain
from vs_lines.control.law import PluckerCommand, plucker_law
from vs_lines.errors import VsLinesError
from vs_lines.geometry.features import FeatureErrors, LineFeatures, feature_errors
from vs_lines.geometry.laser import LaserLine
from vs_lines.geometry.motion import propagate_directions
from vs_lines.geometry.se3 import make_pose, pose_error
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.teach import TEACH_STEPS_M
from vs_lines.servo.cell_loop import CellLoopConfig
from vs_lines.vision import LaserLineLearner, Tracker, VisionResult


class CellSession(NamedTuple):
    """The live cell, its Pinocchio twin, an eye-in-hand renderer and the tracker."""

    cell: vc.Cell
    robot: vr.RobotModel
    renderer: vc.CellRenderer
    tracker: Tracker


class CellTeaching(NamedTuple):
    """Taught at the desired pose: features (s* = 0 on the learned laser line), the laser line, k [px/m]."""

    desired: LineFeatures
    laser_line: LaserLine
    k: float
    q: Array  #: joint positions of the taught pose
    T_world_camera: Array
    vision: VisionResult  #: the taught frame's measurement (lines, junction, spot in pixels)


class CellStep(NamedTuple):
    """One logged cycle."""

    time: float
    T_world_camera: Array
    image: np.ndarray
    vision: VisionResult
    errors: FeatureErrors
    command: PluckerCommand | None


class CellResult(NamedTuple):
    """The outcome: status, steps, final errors, pose errors against the taught pose, timings [ms]."""

    status: str
    steps: int
    errors: FeatureErrors
    translation_error_m: float
    rotation_error_rad: float
    lines_lost: int
    timing_ms: dict[str, float]
    max_abs_omega: float
    message: str
    orientation_held: int  #: cycles whose u̲_i were predicted by eq (20): §4.4 is singular near a plate's plane
    lost_cycles: int  #: cycles without the three edges (held still while re-detecting)
    laser_missing_cycles: int  #: cycles without the laser spot (depth control paused)
    self_occlusion: str = ""  #: when the features were lost: what the arm hid of the trihedron (ground truth)


class CellRun(NamedTuple):
    """A whole run in the cell: its result, what the taught pose taught, and the cell it ran in."""

    result: CellResult
    teaching: CellTeaching
    config: vc.CellConfig


def open_session(config: vc.CellConfig, profile: Literal["quality", "fast"]) -> CellSession:
    """Build the cell, the robot model, a renderer of the eye camera and a tracker with the cell's K."""
    cell = vc.make_cell(config)
    renderer = vc.make_renderer(cell, profile=profile)
    return CellSession(cell, vr.load_robot(config.rig), renderer, Tracker(vc.camera_intrinsics(cell)))


def measure(session: CellSession) -> tuple[np.ndarray, VisionResult]:
    """Render the eye-in-hand image and run the vision on it."""
    image = session.renderer.render()
    return image, session.tracker.track(image)


def go_to(session: CellSession, T_world_camera: Array, q_start: Array = READY_Q) -> Array:
    """Put the arm (at rest) where the camera is at ``T_world_camera``; returns q. UnreachableError if it cannot."""
    q = vr.solve_ik(session.robot, T_world_camera, q_start)
    vc.set_joint_positions(session.cell, q)
    return q


def teach(session: CellSession, T_world_desired: Array) -> CellTeaching:
    """Measure the desired features at the taught pose, learn the laser line and identify k (§4.2)."""
    q = go_to(session, T_world_desired)
    session.tracker.reset()
    image, result = measure(session)
    if not result.ok:
        raise VsLinesError(f"at the taught pose the vision does not see the trihedron: {result.message}")
    session.tracker.teach(image, result)
    learner, spots = LaserLineLearner(), []
    u_l = result.features.junction
    for step in TEACH_STEPS_M:
        go_to(session, T_world_desired @ make_pose(np.eye(3), step * u_l), q)
        seen = measure(session)[1]
        spots.append(seen.spot_px)
        learner.add(seen.spot_px)
    if not np.all(np.isfinite(spots)):
        raise VsLinesError("the laser spot is not seen around the taught pose: aim the laser at the part")
    laser_line = learner.fit(origin_px=result.spot_px)
    k = identify_depth_gain(-TEACH_STEPS_M, laser_line.coordinate(np.array(spots)))
    go_to(session, T_world_desired, q)
    session.tracker.laser_line = laser_line
    session.tracker.reset()
    measure(session)  # a detection: the servo's frames are tracked, so the taught one is too
    desired = measure(session)[1]
    if not desired.ok:
        raise VsLinesError(f"at the taught pose the vision loses the trihedron: {desired.message}")
    return CellTeaching(desired.features, laser_line, k, q, T_world_desired, desired)


@dataclass
class _Counters:
    """What a run counts while it goes (mutable, local to :func:`servo`)."""

    lost: int = 0  #: consecutive cycles without the three edges
    lost_total: int = 0
    held: int = 0  #: consecutive cycles with u predicted by eq (20)
    held_total: int = 0
    laser_missing: int = 0  #: cycles without the laser spot (depth control paused)
    struggling: int = 0  #: consecutive cycles the arm could not follow the screw
    max_omega: float = 0.0


def servo(session: CellSession, config: CellLoopConfig, teaching: CellTeaching, T_world_initial: Array,
          on_step: Callable[[CellStep], None] | None = None,
          progress: Callable[[int, int], None] | None = None) -> CellResult:
    """Servo from ``T_world_initial`` back to the taught pose from rendered images.

    Stops on convergence, the step budget, lost features (after ``config.lost_cycles`` cycles held still while
    the tracker re-detects), a non-finite value (diverged), an arm that cannot follow (unreachable), or Ctrl-C
    (interrupted, the result still returned). When the features are lost and the arm itself hides part of the
    trihedron (ray casts from ground truth, :func:`vs_lines.cell.arm_occlusion`), the message and
    ``self_occlusion`` say so.
    """
    go_to(session, T_world_initial, teaching.q)
    session.tracker.reset()
    schedule = initial_schedule(config.schedule)
    timing: dict[str, list[float]] = {k: [] for k in ("render", "vision", "control", "robot", "physics", "cycle")}
    counters, previous = _Counters(), None
    status, message, i, occlusion = "max_steps", "", 0, ""
    errors, result = feature_errors(teaching.desired, teaching.desired), teaching.vision
    try:
        for i in range(config.max_steps + 1):
            t = i * config.dt
            t0 = time.perf_counter()
            image = session.renderer.render()
            t1 = time.perf_counter()
            result = session.tracker.track(image)
            features = _usable(result, previous, counters, config)
            t2 = time.perf_counter()
            if features is None:  # lost: hold still while the tracker re-detects, up to lost_cycles
                if counters.lost > config.lost_cycles or counters.held > config.max_orientation_hold:
                    status, message = "lost_features", result.message or "edge orientations not computable (§4.4)"
                    occlusion = vc.arm_occlusion(session.cell).describe()
                    if occlusion:
                        message = f"{message}; self-occlusion: {occlusion}"
                    break
                vc.apply_joint_velocity(session.cell, np.zeros(6), config.dt)
                continue
            errors = feature_errors(features, teaching.desired)
            if not bool(features.lines_finite()):
                status, message = "diverged", f"non-finite features at step {i}"
                break
            if _converged(errors, config):
                status = "converged"
                break
            if i == config.max_steps:
                break
            schedule = update_schedule(schedule, config.schedule, t, errors.orientation, errors.image)
            command = plucker_law(features, teaching.desired, config.gains, teaching.k,
                                  activation_weights(schedule, config.schedule, t))
            previous = (features.u, command.screw)
            t3 = time.perf_counter()
            if not np.all(np.isfinite(command.screw)):
                status, message = "diverged", f"non-finite screw at step {i}"
                break
            solution = vr.screw_to_qdot(session.robot, vc.joint_positions(session.cell), command.screw)
            counters.struggling = counters.struggling + 1 if solution.scale < config.min_scale else 0
            if counters.struggling >= config.unreachable_steps:
                status, message = "unreachable", "; ".join(solution.reasons) or "the arm cannot follow the screw"
                break
            t4 = time.perf_counter()
            vc.apply_joint_velocity(session.cell, solution.qdot, config.dt)
            t5 = time.perf_counter()
            counters.max_omega = max(counters.max_omega, float(np.abs(command.screw[3:]).max()))
            if on_step is not None:
                on_step(CellStep(t, vc.camera_pose(session.cell), image, result, errors, command))
            for key, seconds in zip(timing, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t5 - t0), strict=True):
                timing[key].append(seconds * 1e3)
            if progress is not None:
                progress(i + 1, config.max_steps)
    except KeyboardInterrupt:
        status, message = "interrupted", f"interrupted (Ctrl-C) at step {i}"
    translation, rotation = pose_error(vc.camera_pose(session.cell), teaching.T_world_camera)
    lost = sum(1 for name in result.missing if name.startswith("edge"))
    medians = {key: float(np.median(values)) if values else 0.0 for key, values in timing.items()}
    return CellResult(status, i, errors, float(translation), float(rotation), lost, medians, counters.max_omega,
                      message, counters.held_total, counters.lost_total, counters.laser_missing, occlusion)


def _usable(result: VisionResult, previous: tuple[Array, Array] | None, counters: _Counters,
            config: CellLoopConfig) -> LineFeatures | None:
    """The frame's features for the law, or None when the edges are lost; u̲_i predicted by eq (20) from the
    previous cycle where §4.4 is singular (a plate's plane through the optical centre)."""
    if not result.ok:
        counters.lost, counters.lost_total = counters.lost + 1, counters.lost_total + 1
        return None
    counters.lost = 0
    features = result.features
    if np.isnan(features.laser):
        counters.laser_missing += 1
    if np.all(np.isfinite(features.u)):
        counters.held = 0
        return features
    if previous is None:
        counters.held = config.max_orientation_hold + 1
        return None
    counters.held, counters.held_total = counters.held + 1, counters.held_total + 1
    if counters.held > config.max_orientation_hold:
        return None
    u = propagate_directions(previous[0], previous[1], config.dt)
    return LineFeatures(features.h, u, features.junction, features.laser)


def _converged(errors: FeatureErrors, config: CellLoopConfig) -> bool:
    return bool(errors.orientation < config.tol_orientation and errors.image < config.tol_image
                and errors.laser_px < config.tol_laser_px)
