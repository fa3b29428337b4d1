"""The closed loop in the MuJoCo welding cell, from rendered images only: the cell plant
(:mod:`vs_lines.plants.cell_plant`) in the one loop (:mod:`vs_lines.loop.loop`).

One cycle: render the eye-in-hand image → vision (track the three edges, the junction, the laser spot) →
features → the law → camera screw → damped least squares → q̇ → physics for one control period.

Teaching by showing (§4.6, "bring back the camera to a prerecorded position"): at the taught pose the desired
features are measured by the same pipeline; a short known motion along the junction's view line records the
laser spots (the laser's image line, Remark 3) and identifies k (eq 51); small turns about the optical centre
sample the render's quantisation; then the camera is held still for ``STILL_FRAMES`` frames. The mean of those
frames is the taught reference, and the spread of the features over all those frames, each against what it
should measure, is the noise floor the stop rules come from (:mod:`vs_lines.loop.floor`).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.torch import torch_axis
from vs_lines.control.depth import identify_depth_gain
from vs_lines.control.law import PluckerCommand
from vs_lines.control.laws import LawContext, LawSpec, law_spec
from vs_lines.control.measurement import NEEDS, Measurement
from vs_lines.errors import VsLinesError
from vs_lines.geometry.calibration import CameraCalibration
from vs_lines.geometry.features import FeatureErrors, LineFeatures
from vs_lines.geometry.laser import LaserLine, laser_beam
from vs_lines.geometry.se3 import inverse, pose_error, se3_exp, transform_points
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.observe import observe
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.kinematic.teach import DITHER_FRAMES, STILL_FRAMES, TEACH_STEPS_M, TeachingPoses, teaching_poses
from vs_lines.loop.accuracy import (
    PROBE_DOUBLINGS,
    PROBE_FRAMES,
    Accuracy,
    AccuracySetup,
    Probes,
    Requirement,
    TeachingFrames,
    accuracy_setup,
    further_probes,
    probe_displacements,
    probe_errors,
    probe_readings,
    still_frames_needed,
)
from vs_lines.loop.floor import (
    NoiseFloor,
    Tolerances,
    laser_residuals,
    mean_features,
    schedule_from_floor,
    teaching_floor,
    tolerances_from_floor,
)
from vs_lines.loop.loop import LoopSettings, LoopStep, run_loop
from vs_lines.loop.smoothing import smoothing_factor
from vs_lines.model.imaging import Imaging
from vs_lines.model.part import orthogonal_trihedron
from vs_lines.plants.cell_camera import Camera
from vs_lines.plants.cell_loop import CellLoopConfig
from vs_lines.plants.cell_plant import CellPlant, vision_measurement
from vs_lines.settings import RENDER_AHEAD, Profile
from vs_lines.vision import LaserLineLearner, Tracker, VisionResult

#: The cell resolves what its vision measures: its floor is measured, never assumed (this only keeps a
#: tolerance positive if a floor came out exactly zero).
RESOLUTION = Tolerances(orientation=1e-12, image=1e-12, laser_px=1e-9)
#: Frames :func:`teach` renders: the taught frame, the teaching motion, the turns, a re-detection, the still
#: frames.
TEACH_FRAMES = 1 + len(TEACH_STEPS_M) + DITHER_FRAMES + 1 + STILL_FRAMES


class CellSession(NamedTuple):
    """The live cell, its Pinocchio twin, an eye-in-hand renderer, the camera (imaging) and the tracker."""

    cell: vc.Cell
    robot: vr.RobotModel
    renderer: vc.CellRenderer
    tracker: Tracker
    camera: Camera


class CellTeaching(NamedTuple):
    """Taught at the desired pose: features (s* = 0 on the learned laser line), the laser line, k [px/m],
    the baselines' reference measurement and the noise floor."""

    desired: LineFeatures
    laser_line: LaserLine
    k: float
    q: Array  #: joint positions of the taught pose
    T_world_camera: Array
    vision: VisionResult  #: the taught frame's measurement (lines, junction, spot in pixels)
    reference: Measurement  #: the taught measurement every law servoes to (a batch of one)
    floor: NoiseFloor
    frames: TeachingFrames | None = None  #: teaching's frames, for the stated accuracy
    image: np.ndarray | None = None  #: a still frame at the taught pose (RGB), as a recording keeps it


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
    tolerances: Tolerances | None = None  #: the stop rule used (from the noise floor)
    thresholds: tuple[float, float] | None = None  #: the schedule's latches used (T_Ω, depth)
    accuracy: Accuracy | None = None  #: the stated accuracy (from what the run measured)
    tcp_translation_error_m: float = math.nan  #: the torch tip against where the taught pose puts it (truth)


class CellRun(NamedTuple):
    """A whole run in the cell: its result, what the taught pose taught, and the cell it ran in."""

    result: CellResult
    teaching: CellTeaching
    config: vc.CellConfig


def open_session(config: vc.CellConfig, profile: Profile, imaging: Imaging | None = None,
                 calibration: CameraCalibration | None = None,
                 render_ahead: bool = RENDER_AHEAD.default) -> CellSession:
    """Build the cell, the eye camera with its imaging (rendering each frame while the last one is measured with
    ``render_ahead``, by default as ``[cell] render_ahead``), and what knows the camera only by its
    ``calibration`` (None: by the cell's truth, its K, the lens's distortion and the mount): the tracker (K,
    distortion) and the robot model (the mount, where the calibration has one)."""
    cell = vc.make_cell(config)
    imaging = imaging or Imaging()
    camera = Camera(cell, profile, imaging, render_ahead)
    K, distortion = (calibration.K, calibration.distortion) if calibration else (vc.camera_intrinsics(cell),
                                                                                 imaging.distortion)
    rig = config.rig
    if calibration is not None and calibration.T_flange_camera is not None:
        rig = dataclasses.replace(rig, T_flange_camera=calibration.T_flange_camera)
    return CellSession(cell, vr.load_robot(rig), camera.renderer, Tracker(K, distortion=distortion), camera)


def measure(session: CellSession) -> tuple[np.ndarray, VisionResult]:
    """Take a frame with the eye-in-hand camera and run the vision on it."""
    image = session.camera.frame()
    return image, session.tracker.track(image)


def go_to(session: CellSession, T_world_camera: Array, q_start: Array | None = None) -> Array:
    """Put the arm (at rest) where the camera is at ``T_world_camera``, inverse kinematics from ``q_start``
    (default: the arm's ready posture); returns q. UnreachableError if it cannot.

    The camera's frames in flight are dropped (:meth:`Camera.flush`): the next frame measured is of this pose,
    as a real system waits for a fresh frame after a move before it measures."""
    q = vr.solve_ik(session.robot, T_world_camera, session.robot.ready_q if q_start is None else q_start)
    vc.set_joint_positions(session.cell, q)
    session.camera.flush()
    return q


def teach(session: CellSession, T_world_desired: Array,
          progress: Callable[[int, int], None] | None = None) -> CellTeaching:
    """Measure the desired features at the taught pose, learn the laser line, identify k (§4.2) and measure
    the noise floor; ``progress`` hears (frames taken, TEACH_FRAMES)."""
    taken, total = itertools.count(1), [TEACH_FRAMES]
    latest: list[np.ndarray] = []

    def take() -> tuple[np.ndarray, VisionResult]:
        frame = measure(session)
        latest[:] = [frame[0]]
        if progress is not None:
            progress(next(taken), total[0])
        return frame

    q = go_to(session, T_world_desired)
    session.tracker.reset()
    image, result = take()
    if not result.ok:
        raise VsLinesError(f"at the taught pose the vision does not see the trihedron: {result.message}")
    session.tracker.teach(image, result)
    around = teaching_poses(T_world_desired, result.features.junction, float(session.tracker.K[1, 1]))
    motion, turned, laser_line, s_motion = _learn_laser(session, around, q, take, result.spot_px)
    k = identify_depth_gain(-TEACH_STEPS_M, s_motion)
    go_to(session, T_world_desired, q)
    session.tracker.laser_line = laser_line
    session.tracker.reset()
    take()  # a detection: the servo's frames are tracked, so the taught ones are too
    still = _still_frames(take, STILL_FRAMES)
    frames = TeachingFrames(_stack([f.features for f in still]), _stack(motion), _stack(turned), around.rotations,
                            laser_residuals(-TEACH_STEPS_M, s_motion))
    more = still_frames_needed(frames, True) - STILL_FRAMES
    total[0] += more
    still += _still_frames(take, more)
    still_image = latest[0]
    frames = dataclasses.replace(frames, still=_stack([f.features for f in still]))
    desired = mean_features(frames.still)
    first = LineFeatures(*(getattr(frames.still, name)[:STILL_FRAMES] for name in ("h", "u", "junction", "laser")))
    floor = teaching_floor(first, frames.motion, frames.turned, around.rotations, desired, frames.laser_residuals)
    spot = np.nanmean([f.spot_px for f in still], axis=0)
    reference = vision_measurement(session.cell, session.tracker.K, desired, spot, frozenset(NEEDS))
    # the taught pose as the cell has it: the camera where the arm put it (the robot knows it by its calibration)
    taught = CellTeaching(desired, laser_line, k, q, vc.camera_pose(session.cell), still[-1], reference, floor,
                          frames, still_image)
    setup = cell_accuracy(session, taught, law_spec("plucker"), None, Requirement())
    if setup is None:
        return taught
    probes = _probe_teaching(session, taught, setup, q, take, total)
    if probes is None:
        return taught
    go_to(session, taught.T_world_camera, q)
    return taught._replace(frames=dataclasses.replace(frames, probes=probes))


def _learn_laser(session: CellSession, around: TeachingPoses, q: Array,
                 take: Callable[[], tuple[np.ndarray, VisionResult]], taught_spot_px: Array
                 ) -> tuple[list[LineFeatures], list[LineFeatures], LaserLine, Array]:
    """Teaching's known motions: along the junction's view line, the spots learn the laser's image line
    (Remark 3) and their coordinates s the depth gain; the small turns sample the render's quantisation.
    Returns the features of both, the laser line (s = 0 at the taught spot) and the motion's s [px]."""
    learner, spots, motion = LaserLineLearner(), [], []
    for T_world_camera in around.motion:
        go_to(session, T_world_camera, q)
        seen = take()[1]
        spots.append(seen.spot_px)
        motion.append(seen.features)
        learner.add(seen.spot_px)
    if not np.all(np.isfinite(spots)):
        raise VsLinesError("the laser spot is not seen around the taught pose: aim the laser at the part")
    turned = []
    for T_world_camera in around.turned:
        go_to(session, T_world_camera, q)
        turned.append(take()[1].features)
    laser_line = learner.fit(origin_px=taught_spot_px)
    return motion, turned, laser_line, laser_line.coordinate(np.array(spots))


def _probe_teaching(session: CellSession, taught: CellTeaching, setup: AccuracySetup, q: Array,
                    take: Callable[[], tuple[np.ndarray, VisionResult]], total: list[int]) -> Probes | None:
    """The small-motion probe's frames along the estimate's weakest direction, probing twice as far while the
    largest probes do not read their motion (:func:`~vs_lines.loop.accuracy.further_probes`); None where a
    frame's estimate has no variance (nothing to probe). ``total`` counts the frames for the progress bar."""
    steps = probe_displacements(setup.model, float(np.linalg.norm(taught.reference.T_camera_part[0, :3, 3])))
    if not len(steps):
        return None
    displacements: list[Array] = []
    probed: list[LineFeatures] = []
    for _ in range(PROBE_DOUBLINGS + 1):
        total[0] += len(steps) * (PROBE_FRAMES + 1)
        displacements += list(steps)
        probed += [_probe(session, taught.T_world_camera @ se3_exp(step), q, take) for step in steps]
        probes = Probes(np.array(displacements), _stack(probed))
        readings = probe_readings(setup.model, probes.displacements, probe_errors(setup, probes.features))
        steps = further_probes(probes.displacements, readings)
        if not len(steps):
            break
    return probes


def _probe(session: CellSession, T_world_camera: Array, q: Array,
           take: Callable[[], tuple[np.ndarray, VisionResult]]) -> LineFeatures:
    """:data:`PROBE_FRAMES` frames (features stacked) with the camera at ``T_world_camera``, detected afresh."""
    go_to(session, T_world_camera, q)
    session.tracker.reset()
    take()
    return _stack([take()[1].features for _ in range(PROBE_FRAMES)])



def cell_accuracy(session: CellSession, teaching: CellTeaching, law: LawSpec, T_part_desired: Array | None,
                  requirement: Requirement) -> AccuracySetup | None:
    """The stated accuracy's setup of a cell run: the features' sensitivity from the trihedron's model seen by
    the camera as the vision knows it (its K) and the cell's laser mount, around the pose of the part that the
    taught image gives (§4.4 and the laser; the scenario's nominal taught pose where that fails), and the
    torch's tip. None when teaching kept no frames."""
    if teaching.frames is None:
        return None
    config = session.cell.config
    lines = orthogonal_trihedron(config.part.plate_size)
    K = session.tracker.K
    camera = IdealCamera(width=config.camera.width, height=config.camera.height, unbounded=True,
                         pinhole=(float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2])))
    pointer = LaserPointer(*laser_beam(config.laser.baseline_m, config.laser.tilt_deg))
    estimated = teaching.reference.T_camera_part[0]
    T_goal = inverse(estimated) if np.all(np.isfinite(estimated)) else T_part_desired
    if T_goal is None:
        return None

    def features_at(poses: Array) -> LineFeatures:
        return observe(poses, lines, camera, pointer, teaching.laser_line).features

    return accuracy_setup(features_at, T_goal, teaching.reference.features, teaching.frames,
                          "laser_px" in law.controls, law.free, torch_axis()[0], requirement,
                          (RESOLUTION.image, RESOLUTION.laser_px))


def _still_frames(take: Callable[[], tuple[np.ndarray, VisionResult]], count: int) -> list[VisionResult]:
    """``count`` frames at the taught pose, held still (VsLinesError if the vision loses the trihedron)."""
    still = [take()[1] for _ in range(count)]
    lost = [frame.message for frame in still if not frame.ok]
    if lost:
        raise VsLinesError(f"at the taught pose the vision loses the trihedron: {lost[0]}")
    return still


def _stack(features: list[LineFeatures]) -> LineFeatures:
    """N frames' features as one LineFeatures with a leading axis N."""
    return LineFeatures(*(np.stack([getattr(f, name) for f in features]) for name in ("h", "u", "junction", "laser")))


def servo(session: CellSession, config: CellLoopConfig, teaching: CellTeaching, T_world_initial: Array,
          on_step: Callable[[CellStep], None] | None = None,
          progress: Callable[[int, int], None] | None = None, plant: CellPlant | None = None,
          T_part_desired: Array | None = None) -> CellResult:
    """Servo from ``T_world_initial`` back to the taught pose from rendered images, with ``config``'s law.

    Stops as the loop does (:class:`vs_lines.loop.loop.Status`): converged (the controlled errors settled
    within the noise floor), the step budget, lost features (after ``config.lost_cycles`` cycles held still
    while the tracker re-detects; the message says when the arm itself hides the trihedron), a non-finite
    value, an arm that cannot follow, or Ctrl-C. ``plant`` replaces the cell plant (for tests that inject one).
    ``T_part_desired`` is the scenario's taught pose in the part frame: the accuracy model's fallback where the
    taught image gives no pose of the part.
    """
    go_to(session, T_world_initial, teaching.q)
    session.tracker.reset()
    plant = plant or CellPlant(session.cell, session.robot, session.camera, session.tracker, config)
    law = law_spec(config.controller)
    smoothing = smoothing_factor(config.feature_filter, config.dt)
    tolerances = tolerances_from_floor(teaching.floor, RESOLUTION, config.overrides, config.settle_steps, smoothing)
    schedule = schedule_from_floor(config.schedule, teaching.floor, config.overrides)
    settings = LoopSettings(LawContext(config.gains, config.baseline, teaching.k), schedule, tolerances,
                            config.dt, config.max_steps, True, config.lost_cycles, config.min_scale,
                            config.unreachable_steps, smoothing,
                            cell_accuracy(session, teaching, law, T_part_desired, config.requirement))

    def log(step: LoopStep) -> None:
        if plant.image is None or plant.vision is None:
            return
        if step.command is not None and on_step is not None and step.screw.any():
            command = PluckerCommand(*(np.asarray(part)[0] for part in step.command))
            errors = FeatureErrors(*(np.asarray(e)[0] for e in step.errors))
            on_step(CellStep(step.time, plant.taken_pose, plant.image, plant.vision, errors, command))

    result = run_loop(plant, law, teaching.reference, settings, on_step=log if on_step else None, progress=progress)
    T_world_camera = vc.camera_pose(session.cell)
    translation, rotation = pose_error(T_world_camera, teaching.T_world_camera)
    tip = torch_axis()[0]
    tcp_error = float(np.linalg.norm(transform_points(T_world_camera, tip)
                                     - transform_points(teaching.T_world_camera, tip)))
    vision = plant.vision or teaching.vision
    lost = sum(1 for name in vision.missing if name.startswith("edge"))
    errors = FeatureErrors(*(np.asarray(e, dtype=float)[0] for e in result.errors))
    return CellResult(str(result.status[0]), int(result.steps[0]), errors, float(translation), float(rotation), lost,
                      result.timing_ms, float(result.max_abs_omega[0]), str(result.message[0]), plant.held_total,
                      int(result.lost_cycles[0]), plant.laser_missing, plant.self_occlusion, tolerances,
                      (schedule.translation_threshold, schedule.depth_threshold), result.accuracy, tcp_error)
