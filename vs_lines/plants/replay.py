"""The replay plant's run (``vs-lines track``): the vision and a law on recorded frames, with no robot.

For each frame: the vision tracks the trihedron and the laser spot (re-detecting after a loss, as in the cell),
the law computes the camera screw it would command towards the taught features (the schedule on the frames'
own times), and the camera's pose relative to the taught one is estimated from the features and a model of the
part (:mod:`vs_lines.plants.replay_pose`) with its stated accuracy. Frame statuses: ``tracked``,
``lost_features`` (the edges or the junction not seen), ``no_spot`` (the lines seen, the laser spot not: the
depth along the junction's view line is free), ``unreadable_frame``.

What the replay knows of the camera and the laser, in this order: ``--calibration`` (else a vs-lines
recording's own record, else the scenario's [camera]); the learned laser line and k from the recording, else
from the scenario's [laser] mount (the beam's image through K, k from the part's model at the taught pose);
without a laser ([laser] enabled = false) the depth is free and its bound None, never guessed.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from vs_lines.control.activation import ScheduleConfig, activation_weights, initial_schedule, update_schedule
from vs_lines.control.estimates import vision_measurement
from vs_lines.control.laws import LawContext, LawSpec
from vs_lines.control.measurement import NEEDS
from vs_lines.control.pbvs import estimate_pose as pose_from_laser
from vs_lines.errors import ReplayError
from vs_lines.geometry.calibration import CameraCalibration
from vs_lines.geometry.camera import project, view_line
from vs_lines.geometry.features import LineFeatures, feature_errors
from vs_lines.geometry.laser import LaserLine, laser_beam
from vs_lines.geometry.se3 import inverse, pose_error, se3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.interrupt import raise_pending, signals_deferred
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.loop.accuracy import (
    CONFIDENCE,
    EXCLUDES,
    error_vector,
    feature_labels,
    pose_sensitivity,
    tangent_basis,
)
from vs_lines.loop.floor import NoiseFloor, StopOverrides, schedule_from_floor
from vs_lines.loop.loop import Status
from vs_lines.model.part import orthogonal_trihedron
from vs_lines.plants.replay_pose import (
    PartView,
    PoseEstimate,
    SequenceNoise,
    estimate_pose,
    first,
    inconsistency_scale,
    pose_bounds,
    relative_covariance,
    relative_pose,
    weighted_inverse,
)
from vs_lines.plants.replay_sources import Frame, Source
from vs_lines.status import TRACKED
from vs_lines.vision import Tracker, VisionResult

#: Frame statuses, in the results' wording.
LOST_FEATURES, NO_SPOT, UNREADABLE = Status.LOST_FEATURES.value, "no_spot", "unreadable_frame"
FRAME_STATUSES = (TRACKED, LOST_FEATURES, NO_SPOT, UNREADABLE)
#: What a replay's bound is computed from.
SOURCE = "sequence_noise+taught_frame"
#: Weights of the pose estimate before the sequence has measured its noise: one pixel on a line's normal at
#: the focal length, one pixel along the laser line (σ² per component).
PRIOR_PX = 1.0
#: The last frames whose fits' χ² say how much the frames disagree with the model beyond their noise.
CHI2_WINDOW = 50
#: What the depth without the laser leaves free, in words.
FREE_DEPTH = "the distance along the junction's view line (no laser spot)"


@dataclass(frozen=True)
class Camera:
    """What the vision knows of the camera: K (3, 3) [px], distortion, image size, and where it comes from."""

    K: Array
    distortion: tuple[float, ...]
    width: int
    height: int
    source: str

    @classmethod
    def of(cls, calibration: CameraCalibration, source: str) -> Camera:
        """The camera a calibration describes, said to come from ``source``."""
        return cls(np.asarray(calibration.K, float), tuple(calibration.distortion), calibration.width,
                   calibration.height, source)


@dataclass(frozen=True)
class Laser:
    """The laser as the replay knows it: its beam (origin [m], unit direction, camera frame), the learned image
    line and k [px/m] (eq 51), and where they come from."""

    origin: Array
    direction: Array
    line: LaserLine | None
    k: float
    source: str


class Taught(NamedTuple):
    """The taught frame's features, vision, pose estimate and the model's J (m, 6) there."""

    features: LineFeatures
    vision: VisionResult
    estimate: PoseEstimate
    J: Array


class FrameOutcome(NamedTuple):
    """One frame: its results line (JSON), and what a recording shows of it."""

    record: dict[str, Any]
    vision: VisionResult | None = None
    T_part_camera: Array | None = None  #: the estimated pose


@dataclass
class TrackState:
    """What the replay accumulates over the frames."""

    noise: SequenceNoise  #: the tracked frames' error vectors (taught basis), their noise measured as they come
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(FRAME_STATUSES, 0))
    last: dict[str, Any] | None = None  #: the last frame's record that has a pose
    last_added: int = -2  #: the index of the last frame whose errors went into ``noise``
    previous: Array | None = None  #: the last pose estimate, T_part_camera
    schedule: Any = None
    timing: dict[str, list[float]] = field(default_factory=lambda: {"vision": [], "pose": [], "control": []})
    within: list[tuple[bool, bool]] = field(default_factory=list)  #: (translation, rotation) within the bound
    chi2: list[float] = field(default_factory=list)  #: the pose fits' χ², frame by frame


@dataclass(frozen=True)
class ReplaySettings:
    """What a replay takes of its scenario, as plain values (the command reads the scenario once, at the top).

    Attributes:
        name: the scenario's name, for the summary.
        camera: the scenario's camera (used where neither --calibration nor a recording tells it).
        laser_mount: the laser's (baseline [m], tilt [deg]) on the camera, None with [laser] enabled = false.
        plate_size_m: the trihedron's plates.
        T_part_desired: the scenario's taught pose, where the pose estimate starts when the spot is not seen.
        context: the law's gains and baselines' settings (k is the laser's, set by the replay).
        schedule: the activation schedule with its design latches; overrides: those the scenario sets itself.
        dt: the control period, the frames' spacing where the source has no times [s].
    """

    name: str
    camera: Camera
    laser_mount: tuple[float, float] | None
    plate_size_m: float
    T_part_desired: Array
    context: LawContext
    schedule: ScheduleConfig
    overrides: StopOverrides
    dt: float


def camera_of(fallback: Camera, calibration: CameraCalibration | None, source: Source) -> Camera:
    """The camera as the vision knows it: ``calibration``, else the recording's record, else ``fallback`` (the
    scenario's)."""
    if calibration is not None:
        return Camera.of(calibration, "--calibration")
    record = source.teaching.get("camera")
    if record:
        return Camera(np.asarray(record["K"], float), tuple(record["distortion"]), int(record["width"]),
                      int(record["height"]), "the recording")
    return fallback


def laser_of(mount: tuple[float, float] | None, source: Source, camera: Camera, taught_spot_px: Array
             ) -> Laser | None:
    """The laser: the recording's (its learned line and k), else the scenario's mount (baseline [m], tilt
    [deg]) with its image line through K (s = 0 at the taught spot) and k from the model (:func:`model_k`);
    None without a mount or when the taught frame shows no spot."""
    record = source.teaching
    if record.get("laser_line") and record.get("laser"):
        origin, direction = laser_beam(record["laser"]["baseline_m"], record["laser"]["tilt_deg"])
        line = LaserLine(np.asarray(record["laser_line"]["origin_px"], float),
                         np.asarray(record["laser_line"]["direction"], float))
        return Laser(origin, direction, line, float(record["k_px_per_m"]), "the recording")
    if mount is None or not np.isfinite(taught_spot_px).all():
        return None
    origin, direction = laser_beam(*mount)
    near, far = project(camera.K, origin + 0.2 * direction), project(camera.K, origin + 2.0 * direction)
    along = (far - near) / np.linalg.norm(far - near)  # s grows with the spot's depth along the beam
    return Laser(origin, direction, LaserLine(np.asarray(taught_spot_px, float), along), math.nan, "[laser]")


def schedule_of(settings: ReplaySettings, source: Source) -> ScheduleConfig:
    """The activation schedule: the scenario's, its latches raised to the noise floor a vs-lines recording
    carries as the closed loop raised them (:func:`~vs_lines.loop.floor.schedule_from_floor`); the design
    defaults elsewhere (a replay has no teaching floor of its own)."""
    floor = source.teaching.get("noise_floor")
    if not floor:
        return settings.schedule
    return schedule_from_floor(settings.schedule, NoiseFloor(**floor), settings.overrides)


def part_view(plate_size_m: float, camera: Camera, laser: Laser | None) -> PartView:
    """The model the poses are estimated with: the trihedron seen by the vision's K, with the laser."""
    ideal = IdealCamera(width=camera.width, height=camera.height, unbounded=True,
                        pinhole=(float(camera.K[0, 0]), float(camera.K[1, 1]), float(camera.K[0, 2]),
                                 float(camera.K[1, 2])))
    pointer = LaserPointer(laser.origin, laser.direction) if laser is not None else None
    return PartView(orthogonal_trihedron(plate_size_m), ideal, pointer, laser.line if laser else None)


def model_k(view: PartView, T_part_camera: Array, step_m: float = 1e-4) -> float:
    """k = ds/dz [px/m] of eq (51): the spot's coordinate along its image line per metre of the camera moving
    back along its optical axis, from the model at the taught pose (central differences)."""
    poses = T_part_camera @ se3_exp(np.array([[0.0, 0, -step_m, 0, 0, 0], [0.0, 0, step_m, 0, 0, 0]]))
    s = np.asarray(view.features(poses).laser, dtype=float)
    return float((s[1] - s[0]) / (2.0 * step_m))


def prior_variance(view: PartView) -> Array:
    """The error components' variances (m,) before the sequence has measured them (:data:`PRIOR_PX`)."""
    f = float(view.camera.K[1, 1])
    lines = np.full(2 * len(view.lines.starts), (PRIOR_PX / f) ** 2)
    return np.concatenate([lines, [PRIOR_PX**2]]) if view.laser else lines


def start_pose(features: LineFeatures, spot_px: Array, camera: Camera, laser: Laser | None,
               fallback: Array) -> Array:
    """A first pose (T_part_camera) for the Gauss–Newton: from §4.4's directions and the laser's distance where
    the spot is seen, else ``fallback``."""
    if laser is None or not np.isfinite(spot_px).all() or not np.isfinite(features.u).all():
        return fallback
    ray = view_line(np.linalg.inv(camera.K), spot_px)
    T_camera_part = pose_from_laser(features.u, features.junction, ray, laser.origin, laser.direction)
    return inverse(T_camera_part) if np.isfinite(T_camera_part).all() else fallback


class Replay:
    """The replay of one source: the taught reference, then :meth:`frame` for each recorded frame."""

    def __init__(self, source: Source, settings: ReplaySettings, law: LawSpec, camera: Camera,
                 taught_image: np.ndarray) -> None:
        self.source, self.settings, self.law, self.camera = source, settings, law, camera
        self.last_image: np.ndarray | None = None  #: the last frame read (for a recording)
        self.tracker = Tracker(camera.K, distortion=camera.distortion)
        vision = self._taught_vision(taught_image)
        self.laser = laser_of(settings.laser_mount, source, camera, vision.spot_px)
        self.tracker.laser_line = self.laser.line if self.laser is not None else None
        vision = self._taught_vision(taught_image)
        plate = source.teaching.get("part", {}).get("plate_size_m", settings.plate_size_m)
        self.view = part_view(float(plate), camera, self.laser)
        self.variance = prior_variance(self.view)
        T0 = start_pose(vision.features, vision.spot_px, camera, self.laser, settings.T_part_desired)
        estimate = estimate_pose(self.view, vision.features, T0, self.variance)
        if not estimate.converged:
            raise ReplayError("the taught frame's pose does not follow from its lines and the part's model (check "
                              "the calibration, [part] plate_size and [laser])")
        self.taught = Taught(vision.features, vision, estimate, _jacobian(self.view, estimate.T_part_camera))
        if self.laser is not None and not math.isfinite(self.laser.k):
            self.laser = Laser(self.laser.origin, self.laser.direction, self.laser.line,
                               model_k(self.view, estimate.T_part_camera), self.laser.source)
        self.basis = tangent_basis(vision.features.h)
        self.reference = vision_measurement(camera.K, vision.features, vision.spot_px, frozenset(NEEDS),
                                            self._beam(), float(plate))
        self.plate = float(plate)
        self.context = settings.context._replace(k=self.laser.k if self.laser else 1.0)
        self.schedule_config = schedule_of(settings, source)
        self.state = TrackState(SequenceNoise(len(self.variance)),
                                schedule=initial_schedule(self.schedule_config, (1,)))
        self.truth_taught = (np.asarray(source.teaching["taught_T_part_camera"], float)
                             if "taught_T_part_camera" in source.teaching else None)

    def _beam(self) -> tuple[Array, Array]:
        return (self.laser.origin, self.laser.direction) if self.laser else (np.zeros(3), np.array([0.0, 0, 1]))

    def _taught_vision(self, image: np.ndarray) -> VisionResult:
        self.tracker.reset()
        vision = self.tracker.track(image)
        if not vision.ok:
            raise ReplayError(f"the taught image: the vision does not see the trihedron ({vision.message}); give "
                              "--taught IMAGE, a frame that shows the three edges and the junction")
        self.tracker.teach(image, vision)
        return vision

    def frame(self, frame: Frame, dt: float) -> FrameOutcome:
        """One frame through the vision, the pose estimate and the law."""
        state = self.state
        record: dict[str, Any] = {"frame": frame.index, "time_s": frame.time_s, "status": UNREADABLE,
                                  "message": frame.problem, "screw": None, "pose": None,
                                  "accuracy": self._unknown("the frame is unreadable")}
        if frame.image is None:
            state.counts[UNREADABLE] += 1
            return FrameOutcome(record)
        t0 = time.perf_counter()
        self.last_image = frame.image
        try:
            vision = self.tracker.track(frame.image)
        except ReplayError as exc:  # an image the vision refuses (a size that is not the camera's)
            state.counts[UNREADABLE] += 1
            return FrameOutcome({**record, "message": str(exc)})
        t1 = time.perf_counter()
        state.timing["vision"].append((t1 - t0) * 1e3)
        if not vision.ok or not np.isfinite(vision.features.u).all():
            state.counts[LOST_FEATURES] += 1
            state.previous = None
            return FrameOutcome({**record, "status": LOST_FEATURES, "message": vision.message or "edge orientations "
                                 "not computable (§4.4)", "accuracy": self._unknown("the lines are not seen")}, vision)
        laser = self.view.laser
        lines_only = laser and not np.isfinite(vision.spot_px).all()  # the spot not seen: the lines alone
        status = NO_SPOT if lines_only else TRACKED
        if not lines_only:
            state.noise.add(error_vector(vision.features, self.taught.features, self.basis, laser),
                            frame.index == state.last_added + 1)  # no frame between them lost or left out
            state.last_added = frame.index
        variance, differences = state.noise.variance()
        measured = bool(np.isfinite(variance).all())
        weights = np.maximum(variance, 1e-12 * variance.max()) if measured else self.variance
        if measured:  # the taught pose with the same weights: a model's mismatch then cancels in the relative pose
            self._reestimate_taught(weights)
        rows = slice(0, -1) if lines_only else slice(None)
        view = PartView(self.view.lines, self.view.camera, None, None) if lines_only else self.view
        start = state.previous if state.previous is not None else start_pose(
            vision.features, vision.spot_px, self.camera, self.laser, self.taught.estimate.T_part_camera)
        current = estimate_pose(view, vision.features, start, weights[rows])
        t2 = time.perf_counter()
        state.timing["pose"].append((t2 - t1) * 1e3)
        record.update(status=status, message="laser spot not seen" if lines_only else "",
                      **self._pose(current, weights, rows, measured, differences, laser and not lines_only, frame))
        if current.converged:
            state.previous = current.T_part_camera
        record["screw"] = self._screw(vision, frame, dt)
        state.timing["control"].append((time.perf_counter() - t2) * 1e3)
        state.counts[status] += 1
        state.last = record
        return FrameOutcome(record, vision, current.T_part_camera)

    def _reestimate_taught(self, weights: Array) -> None:
        """The taught frame's pose by the same weighted estimate as the frames' (from its last estimate)."""
        estimate = estimate_pose(self.view, self.taught.features, self.taught.estimate.T_part_camera, weights)
        if estimate.converged:
            self.taught = self.taught._replace(estimate=estimate, J=_jacobian(self.view, estimate.T_part_camera))

    def _pose(self, current: PoseEstimate, variance: Array, rows: slice, measured: bool, differences: int,
              spot: bool, frame: Frame) -> dict[str, Any]:
        """The results' ``pose`` and ``accuracy`` of a frame (``variance`` (m,) the weights, ``rows`` those it
        was estimated with; ``spot``: the depth is measured), and its check against the truth where known."""
        translation, rotation = relative_pose(self.taught.estimate.T_part_camera, current.T_part_camera)
        pose = {"translation_m": translation.tolist() if spot else None, "rotation_vector": rotation.tolist()}
        if not current.converged:
            return {"pose": pose, "accuracy": self._unknown("the pose estimate did not converge")}
        if not measured:
            return {"pose": pose, "accuracy": self._unknown(f"the noise is measured on {differences} windows of "
                                                            "frames so far, too few")}
        taught_G = weighted_inverse(self.taught.J[rows], variance[rows])
        self.state.chi2.append(current.chi2)
        scale = inconsistency_scale(self.state.chi2[-CHI2_WINDOW:], 1)
        cov = scale * relative_covariance(self.taught.estimate.T_part_camera, current.T_part_camera, taught_G,
                                          current.G, variance[rows])
        t_bound, r_bound = pose_bounds(cov)
        accuracy = {"translation_m": t_bound if spot else None, "rotation_deg": r_bound, "confidence": CONFIDENCE,
                    "source": SOURCE, "excludes": list(EXCLUDES), "free": "" if spot else FREE_DEPTH,
                    "frames": differences, "limited_by": _limited_by(cov, current.G, variance[rows], self.view,
                                                                      spot)}
        self._check_truth(frame, current.T_part_camera, accuracy)
        return {"pose": pose, "accuracy": accuracy}

    def _check_truth(self, frame: Frame, T_part_camera: Array, accuracy: dict[str, Any]) -> None:
        """Where the recording knows the truth: whether the estimated pose relative to the taught one is within
        its stated bound of the true relative pose (reports only)."""
        if frame.truth is None or self.truth_taught is None or accuracy["translation_m"] is None:
            return
        translation, rotation = pose_error(inverse(self.taught.estimate.T_part_camera) @ T_part_camera,
                                           inverse(self.truth_taught) @ frame.truth)
        self.state.within.append((bool(translation <= accuracy["translation_m"]),
                                  bool(np.degrees(rotation) <= accuracy["rotation_deg"])))

    def _screw(self, vision: VisionResult, frame: Frame, dt: float) -> list[float] | None:
        """The camera screw (v, ω) [m/s, rad/s] the law commands from this frame (None when not finite)."""
        state = self.state
        t = frame.time_s if frame.time_s is not None else frame.index * dt
        measurement = vision_measurement(self.camera.K, vision.features, vision.spot_px, self.law.needs,
                                         self._beam(), self.plate)
        errors = feature_errors(measurement.features, self.reference.features)
        state.schedule = update_schedule(state.schedule, self.schedule_config, t, errors.orientation, errors.image)
        w_h, w_l = activation_weights(state.schedule, self.schedule_config, t)
        context = self.context._replace(weights=(w_h, w_l if self.laser is not None else 0.0))
        screw = np.asarray(self.law.command(measurement, self.reference, context).screw, dtype=float)[0]
        return screw.tolist() if np.isfinite(screw).all() else None

    def _unknown(self, reason: str) -> dict[str, Any]:
        return {"translation_m": None, "rotation_deg": None, "confidence": CONFIDENCE, "source": SOURCE,
                "excludes": list(EXCLUDES), "free": "" if self.laser is not None else FREE_DEPTH, "frames": 0,
                "limited_by": reason}


def _jacobian(view: PartView, T: Array) -> Array:
    """J (m, 6) of the model's error vector at pose T (its own features as the reference)."""
    model = first(view.features(T[None]))
    return pose_sensitivity(view.features, T, model, tangent_basis(model.h), view.laser)


def _limited_by(cov: Array, G: Array, variance: Array, view: PartView, laser: bool) -> str:
    """What limits the translation bound: its widest direction and the feature contributing most to it."""
    values, vectors = np.linalg.eigh(cov[:3, :3])
    axis = vectors[:, -1] * np.sign(vectors[np.argmax(np.abs(vectors[:, -1])), -1])
    share = (axis @ G[:3]) ** 2 * variance
    labels = feature_labels(len(view.lines.starts), laser)
    feature = labels[int(np.argmax(share))] if np.isfinite(share).all() and share.sum() > 0 else "nothing measured"
    return (f"translation along ({axis[0]:+.2f}, {axis[1]:+.2f}, {axis[2]:+.2f}) (taught camera frame, σ "
            f"{1e3 * math.sqrt(max(values[-1], 0.0)):.3g} mm), mostly from the noise of {feature}")


def replay_frames(replay: Replay, frames: Iterator[Frame], dt: float,
                  on_frame: Callable[[FrameOutcome], None]) -> str:
    """Run every frame through the replay, handing each record to ``on_frame``; the run's status: ``tracked``
    when a frame was tracked, ``lost_features`` when none, ``interrupted`` on Ctrl-C (the frames done kept).
    Each frame is whole: a signal while one is measured and handed on arrives once it has been (a frame's
    tens of milliseconds), so the summary's count and the frames handed on agree."""
    try:
        for frame in frames:
            raise_pending()  # a signal whose exception a finaliser dropped (a video decoder's) ends it here
            with signals_deferred():
                on_frame(replay.frame(frame, dt))
    except KeyboardInterrupt:
        return "interrupted"
    return TRACKED if replay.state.counts[TRACKED] + replay.state.counts[NO_SPOT] else LOST_FEATURES


def track_summary(replay: Replay, status: str, law: str) -> dict[str, Any]:
    """The summary of a replay: counts by frame status, the last pose and its accuracy, where the camera and
    the laser came from, the measured noise, the timings, and (a vs-lines recording) how often the estimate
    was within its stated bound of the truth."""
    state = replay.state
    counts = state.counts
    frames = sum(counts.values())
    last = state.last
    within = np.array(state.within, dtype=bool).reshape(-1, 2)
    summary: dict[str, Any] = {
        "source": str(replay.source.path), "kind": replay.source.kind, "scenario": replay.settings.name,
        "controller": law, "status": status, "frames": frames, "tracked": counts[TRACKED] + counts[NO_SPOT],
        "lost": counts[LOST_FEATURES] + counts[UNREADABLE], "by_status": dict(counts),
        "last": None if last is None else {k: last[k] for k in ("frame", "status", "pose", "accuracy", "screw")},
        "camera": {"source": replay.camera.source, "width": replay.camera.width, "height": replay.camera.height},
        "laser": None if replay.laser is None else {"source": replay.laser.source, "k_px_per_m": abs(replay.laser.k)},
        "timing_ms": {key: float(np.median(v)) if v else 0.0 for key, v in state.timing.items()},
    }
    if len(within):
        summary["truth"] = {"frames": len(within), "translation_within_bound": float(within[:, 0].mean()),
                            "rotation_within_bound": float(within[:, 1].mean())}
    return summary
