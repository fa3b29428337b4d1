"""A kinematic run: the ideal-camera plant (:mod:`vs_lines.kinematic.plant`) in the one loop
(:mod:`vs_lines.loop.loop`), taught with its noise floor, recorded cycle by cycle if asked.

Teaching: the desired features, laser line and k (:func:`vs_lines.kinematic.teach.teach`); then the camera
measures the taught pose ``STILL_FRAMES`` times and over the teaching motion, through the same (possibly
perturbed) measurement as the servo: their mean is the taught reference and their spread the noise floor
(:mod:`vs_lines.loop.floor`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from vs_lines.control.activation import ScheduleConfig
from vs_lines.control.gains import Gains
from vs_lines.control.laws import BaselineConfig, LawContext, LawSpec, law_spec
from vs_lines.control.measurement import NEEDS, Measurement
from vs_lines.errors import ScenarioError
from vs_lines.geometry.features import FeatureErrors, LineFeatures, feature_errors
from vs_lines.geometry.se3 import pose_error
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.observe import Observation, observe
from vs_lines.kinematic.perturb import Measurer, Perturbation
from vs_lines.kinematic.plant import KinematicPlant, measurement_of
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.kinematic.teach import STILL_FRAMES, TEACH_STEPS_M, Teaching, TeachingPoses, teach, teaching_poses
from vs_lines.loop.accuracy import (
    Accuracy,
    AccuracySetup,
    Requirement,
    TeachingFrames,
    accuracy_setup,
    still_frames_needed,
)
from vs_lines.loop.floor import (
    NoiseFloor,
    StopOverrides,
    Tolerances,
    laser_residuals,
    mean_features,
    nanmean,
    schedule_from_floor,
    teaching_floor,
    tolerances_from_floor,
)
from vs_lines.loop.loop import STATUSES, LoopSettings, LoopStep, Status, run_loop
from vs_lines.loop.smoothing import smoothing_factor
from vs_lines.model.part import LineSet, orthogonal_trihedron
from vs_lines.validation import Spec, check_fields

#: What the ideal simulator resolves: its errors are exact to rounding, so an ideal run stops here.
RESOLUTION = Tolerances(orientation=1e-9, image=1e-9, laser_px=1e-6)

__all__ = ["RESOLUTION", "STATUSES", "History", "KinematicSetup", "SimulationResult", "Status", "simulate"]


#: Ranges of :class:`KinematicSetup`'s own scalar fields (a scenario's keys may narrow them).
SETUP_FIELDS = {
    "translation_law": Spec("choice", choices=("trihedron", "depth_weighted")),  # eq (49) or eq (47)
    "dt": Spec("float", low=0.0, open_low=True, unit="s"),
    "max_steps": Spec("int", low=1),
}


@dataclass(frozen=True)
class KinematicSetup:
    """Everything a kinematic run needs besides the poses."""

    lines: LineSet = field(default_factory=orthogonal_trihedron)
    camera: IdealCamera = field(default_factory=IdealCamera)
    laser: LaserPointer | None = field(default_factory=LaserPointer)
    gains: Gains = field(default_factory=Gains)
    schedule: ScheduleConfig = field(default_factory=ScheduleConfig)
    translation_law: str = "trihedron"  #: "trihedron" (eq 49) or "depth_weighted" (eq 47, desired depths)
    controller: str | LawSpec = "plucker"  #: a law's name (:data:`vs_lines.control.laws.LAWS`) or a LawSpec
    perturbation: Perturbation = field(default_factory=Perturbation)  #: robustness conditions (none by default)
    seed: int = 0  #: seeds the perturbation's noise and drops
    baseline: BaselineConfig = field(default_factory=BaselineConfig)
    dt: float = 0.02  #: control period [s]
    max_steps: int = 5000
    overrides: StopOverrides = field(default_factory=StopOverrides)  #: tolerances and latches a scenario sets
    settle_steps: int = 10  #: cycles the errors must stay within the tolerances
    feature_filter: float = 0.0  #: time constant of the features' exponential filter [s] (0: none)
    requirement: Requirement = Requirement()  #: the accuracy a run must state to end converged

    def __post_init__(self) -> None:
        check_fields(self, SETUP_FIELDS, ScenarioError)
        law_spec(self.controller)  # validates the name

    @property
    def law(self) -> LawSpec:
        """The law this setup runs."""
        return law_spec(self.controller)


class History(NamedTuple):
    """Per step (S + 1 samples for S steps) and per run (B); controls hold S + 1 rows, the last one zero."""

    time: Array  #: (S+1,) [s]
    T_part_camera: Array  #: (S+1, B, 4, 4)
    h: Array  #: (S+1, B, n, 3)
    u: Array  #: (S+1, B, n, 3)
    laser: Array  #: (S+1, B) s [px]
    spot_px: Array  #: (S+1, B, 2)
    errors: FeatureErrors  #: each (S+1, B)
    screw: Array  #: (S+1, B, 6) camera screw (v, ω) [m/s, rad/s]
    Omega: Array  #: (S+1, B, 3) eq (43)
    V_h: Array  #: (S+1, B, 3)
    V_l: Array  #: (S+1, B, 3)


class SimulationResult(NamedTuple):
    """Outcome per run (B): status, steps taken, final measured and ground-truth errors; timings [ms]."""

    status: Array  #: (B,) of :class:`Status` (never running)
    steps: Array  #: (B,) steps until the stop
    errors: FeatureErrors  #: final, each (B,), of the exact features (ground truth)
    translation_error_m: Array  #: (B,) camera position against the desired pose
    rotation_error_rad: Array  #: (B,)
    lines_lost: Array  #: (B,) lines out of view or unmeasurable at the stop
    path_length_m: Array  #: (B,) length of the camera centre's path [m]
    min_plane_distance_m: Array  #: (B,) closest approach of the camera centre to a plane of the part frame [m]
    max_junction_offset_px: Array  #: (B,) farthest the junction's image went from the image centre [px]
    teaching: Teaching
    timing_ms: dict[str, float]  #: medians per step: vision (observe), control, physics (integration), cycle
    history: History | None
    floor: NoiseFloor  #: measured at the taught pose
    tolerances: Tolerances  #: the stop rule used
    schedule: ScheduleConfig  #: the schedule used, latches from the floor
    message: Array  #: (B,) why a run stopped, in words ("" when converged)
    accuracy: Accuracy | None  #: each run's stated accuracy (from what it measured, never from the truth above)


class Taught(NamedTuple):
    """Teaching's outcome in the kinematic simulator: the reference measurement, the noise floor and the frames
    the floor and the stated accuracy come from."""

    teaching: Teaching
    desired: Measurement
    floor: NoiseFloor
    frames: TeachingFrames


def teach_with_floor(setup: KinematicSetup, T_part_desired: Array) -> Taught:
    """Teach at ``T_part_desired``, measuring the reference and the floor through the run's own measurement
    (its pixel noise and calibration errors; frames are neither dropped nor late while teaching). Frames that
    differ from one another (noise) make teaching take more still frames than ``STILL_FRAMES``
    (:func:`~vs_lines.loop.accuracy.still_frames_needed`): they sharpen the reference; the floor stays that of
    teaching's usual mix, ``STILL_FRAMES`` still frames, the motion and the turns."""
    teaching = teach(T_part_desired, setup.lines, setup.camera, setup.laser)
    laser = setup.laser or LaserPointer()
    seen, around = _teaching_views(setup, teaching, T_part_desired, STILL_FRAMES)
    frames = _split(seen.features, around, teaching)
    needed = still_frames_needed(frames, teaching.laser_line is not None)
    if needed > STILL_FRAMES:
        seen, around = _teaching_views(setup, teaching, T_part_desired, needed)
        frames = _split(seen.features, around, teaching)
    reference = _mean_observation(seen, len(around.still))
    one = reference.features
    floor = teaching_floor(_frames(frames.still, 0, STILL_FRAMES), frames.motion, frames.turned, around.rotations,
                           LineFeatures(one.h[0], one.u[0], one.junction[0], one.laser[0]), frames.laser_residuals)
    desired = measurement_of(reference, frozenset(NEEDS), setup.camera, laser)
    return Taught(teaching._replace(desired=desired.features), desired, floor, frames)


def _teaching_views(setup: KinematicSetup, teaching: Teaching, T_part_desired: Array, still_frames: int
                    ) -> tuple[Observation, TeachingPoses]:
    """Teaching's frames (still, motion, turned, in that order) as the run's measurement gives them."""
    perturbation = dataclasses.replace(setup.perturbation, drop_rate=0.0, latency_steps=0)
    around = teaching_poses(T_part_desired, teaching.desired.junction, float(setup.camera.K[1, 1]), still_frames)
    poses = np.concatenate([around.still, around.motion, around.turned])
    measurer = Measurer(perturbation, setup.camera.K, teaching.laser_line, len(poses), setup.seed + 1)
    laser = setup.laser or LaserPointer()
    return measurer(observe(poses, setup.lines, setup.camera, laser, teaching.laser_line)), around


def _split(f: LineFeatures, around: TeachingPoses, teaching: Teaching) -> TeachingFrames:
    """Teaching's frames by kind, with the residuals of s about its fit over the motion (eq 51)."""
    still, moved = len(around.still), len(around.still) + len(around.motion)
    residuals = (laser_residuals(-TEACH_STEPS_M, np.asarray(f.laser[still:moved]))
                 if teaching.laser_line is not None else np.zeros(0))
    return TeachingFrames(_frames(f, 0, still), _frames(f, still, moved), _frames(f, moved, len(f.h)),
                          around.rotations, residuals)


def _frames(f: LineFeatures, a: int, b: int) -> LineFeatures:
    return LineFeatures(f.h[a:b], f.u[a:b], f.junction[a:b], f.laser[a:b])


def _mean_observation(seen: Observation, still: int) -> Observation:
    """The reference: the mean of the first ``still`` frames (features, spot, points), as a batch of one."""
    features = mean_features(LineFeatures(*(getattr(seen.features, f)[:still]
                                            for f in ("h", "u", "junction", "laser"))))
    batch_of_one = LineFeatures(features.h[None], features.u[None], features.junction[None], features.laser[None])
    return seen._replace(features=batch_of_one, **{
        name: nanmean(getattr(seen, name)[:still])[None]
        for name in ("spot_px", "points_xy", "points_depth", "depth", "lines_in_view", "in_view")})


def simulate(
    setup: KinematicSetup,
    T_part_desired: Array,
    T_part_initial: Array,
    keep_history: bool = True,
    progress: Callable[[int, int], None] | None = None,
    on_step: Callable[[LoopStep], None] | None = None,
) -> SimulationResult:
    """Servo every initial pose (B, 4, 4) (or one, (4, 4)) to ``T_part_desired`` (4, 4) with the setup's law.

    The desired features, laser line, k and the noise floor are taught at the desired pose first
    (:func:`teach_with_floor`); the stop rule and the schedule's latches come from the floor unless the
    setup's ``overrides`` set them.
    """
    taught = teach_with_floor(setup, T_part_desired)
    teaching, law = taught.teaching, setup.law
    plant = KinematicPlant(T_part_initial, setup.lines, setup.camera, setup.laser, teaching.laser_line,
                           setup.perturbation, setup.seed)
    smoothing = smoothing_factor(setup.feature_filter, setup.dt)
    tolerances = tolerances_from_floor(taught.floor, RESOLUTION, setup.overrides, setup.settle_steps, smoothing)
    schedule = schedule_from_floor(setup.schedule, taught.floor, setup.overrides)
    use_laser = teaching.laser_line is not None
    settings = LoopSettings(
        context=LawContext(setup.gains, setup.baseline, teaching.k,
                           depth_weighted=setup.translation_law == "depth_weighted"),
        schedule=schedule, tolerances=tolerances, dt=setup.dt, max_steps=setup.max_steps,
        use_laser=use_laser, smoothing=smoothing,
        accuracy=kinematic_accuracy(setup, taught, T_part_desired, use_laser and "laser_px" in law.controls))
    rows: list[tuple] = []
    hooks = [h for h in (on_step, _recorder(plant, rows) if keep_history else None) if h is not None]
    result = run_loop(plant, law, taught.desired, settings, on_step=_fan_out(hooks), progress=progress)

    if keep_history and not rows:  # interrupted before its first cycle: the one sample is where it started
        m, _ = plant.measure(law.needs)
        _recorder(plant, rows)(LoopStep(0, 0.0, m, feature_errors(m.features, taught.desired.features), None,
                                        np.zeros((plant.batch, 6)), result.status))
    final_obs = plant.observe()
    final = feature_errors(final_obs.features, teaching.desired)
    translation, rotation = pose_error(plant.T, T_part_desired)
    history = _stack(rows, setup.dt) if keep_history else None
    lines_lost = (~final_obs.lines_in_view).sum(-1)
    return SimulationResult(result.status, result.steps, final, translation, rotation, lines_lost,
                            plant.path_length_m, plant.min_plane_distance_m, plant.max_junction_offset_px, teaching,
                            result.timing_ms, history, taught.floor, tolerances, schedule, result.message,
                            result.accuracy)


def kinematic_accuracy(setup: KinematicSetup, taught: Taught, T_part_desired: Array, laser: bool) -> AccuracySetup:
    """The stated accuracy's setup of a kinematic run: the features' sensitivity from the line set the
    simulator knows, seen by the camera (with the intrinsics the controller believes) around the taught pose."""
    camera = setup.camera
    pointer = setup.laser or LaserPointer()

    def features_at(poses: Array) -> LineFeatures:
        return observe(poses, setup.lines, camera, pointer, taught.teaching.laser_line).features

    return accuracy_setup(features_at, T_part_desired, taught.desired.features, taught.frames, laser,
                          setup.law.free, requirement=setup.requirement,
                          resolution=(RESOLUTION.image, RESOLUTION.laser_px))


def _fan_out(hooks: list[Callable[[LoopStep], None]]) -> Callable[[LoopStep], None] | None:
    if not hooks:
        return None
    if len(hooks) == 1:
        return hooks[0]

    def every(step: LoopStep) -> None:
        for hook in hooks:
            hook(step)

    return every


def _recorder(plant: KinematicPlant, rows: list[tuple]) -> Callable[[LoopStep], None]:
    """A hook that keeps every cycle's pose, features, errors and controls."""
    def keep(step: LoopStep) -> None:
        command = step.command
        zero = np.zeros((plant.batch, 3))
        parts = (command.Omega, command.V_h, command.V_l) if command is not None else (zero, zero, zero)
        f = step.measurement.features
        rows.append((plant.T, f.h, f.u, f.laser, step.measurement.spot_px, step.errors, step.screw) + parts)

    return keep


def _stack(rows: list[tuple], dt: float) -> History:
    T, h, u, laser, spot, errors, screw, Omega, V_h, V_l = (list(column) for column in zip(*rows, strict=True))
    stacked_errors = FeatureErrors(*(np.stack(values) for values in zip(*errors, strict=True)))
    return History(
        time=np.arange(len(rows)) * dt, T_part_camera=np.stack(T), h=np.stack(h), u=np.stack(u),
        laser=np.stack(laser), spot_px=np.stack(spot), errors=stacked_errors, screw=np.stack(screw),
        Omega=np.stack(Omega), V_h=np.stack(V_h), V_l=np.stack(V_l),
    )

