"""Stop rules from the measured noise floor.

At the taught pose, teaching measures the features over three kinds of frame, each against what it should
measure:

- the camera held still: the sensor's temporal noise (a noise-free render gives the same image every time);
- the small teaching motion along the junction's view line u̲_l (§4.2), during which h̲_i, u̲_i and u̲_l do not
  change (a translation along the view line of a point of every line keeps each interpretation plane) and s
  moves smoothly with the displacement (eq 51): the laser's error;
- the camera turned about its optical centre by 0.005–0.05 px of image motion
  (``kinematic.teach.dither_rotations``): every image line shifts across its pixels, which samples how the
  render's quantisation moves the measured lines, most of a noise-free render's error (still frames and the
  motion along u̲_l leave the lines where they are and miss it); the true features of a turned camera are the
  taught ones rotated, known without depth. The turns stay that small on purpose: the error a turn of a pixel
  or more samples (≈ 1e-3, the vision's absolute accuracy) is far above what a servoed camera, which comes
  back to the taught image, still sees.

The spread of each error over those frames is the **noise floor**: the error a perfectly placed camera still
measures.

From it the loop derives, unless a scenario sets them:

- the tolerances: a run has converged when each error its law controls has settled within its floor: over
  the last ``settle_steps`` cycles its median is within the floor and no cycle exceeded ``TOLERANCE_FACTOR``
  floors (:class:`Settling`). A noisy error settles at the floor; a noise-free one keeps falling while the
  servo still corrects a real error, and stops once it is below what the measurement resolves;
- a law that leaves a DoF free may come to rest away from the taught pose, where that floor need not hold;
  it has also settled once its errors stop falling within ``LATCH_FACTOR`` floors (:class:`Settling`);
- every law has also settled once its errors have stayed within ``LATCH_FACTOR`` floors for
  ``PLATEAU_WINDOWS`` windows on end (``PLATEAU_WINDOWS × settle_steps`` cycles, 4 s by default: four time
  constants of the default gains, after which what is left of a real error is 2 %): the image the servo
  comes back to need not be the taught one (a part placed elsewhere is lit differently; a frame seen through
  another camera pose samples the render differently), and its vision error is then a plateau a little above
  the taught floor, which no amount of servoing removes. Such a run is ``converged`` with a ``message`` that
  says it came to rest above the floor;
- the latches of the schedule: T_Ω of eq (40), the orientation error that starts the translation, and the
  partial-pose error that starts depth control (§4.5), at least ``LATCH_FACTOR`` × the floor, so that noise
  cannot keep them shut.

The floor is the 95th percentile of each error over the frames; a plant can declare a resolution below which
errors are not resolved (the ideal simulator's rounding), which the tolerances never go below.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from vs_lines.control.activation import ScheduleConfig
from vs_lines.errors import ScenarioError
from vs_lines.geometry.features import FeatureErrors, LineFeatures, feature_errors, turned_features
from vs_lines.geometry.vectors import Array, normalize
from vs_lines.loop.smoothing import noise_factor
from vs_lines.validation import Spec, check_fields

#: No cycle of a settled window may exceed this many floors (the floor is a 95th percentile: a camera at the
#: taught pose measures errors below 3 floors with near certainty).
TOLERANCE_FACTOR = 3.0
#: The schedule's latches are at least this many floors, so that they open under noise.
LATCH_FACTOR = 5.0
#: Windows of ``settle_steps`` cycles on end within ``LATCH_FACTOR`` floors after which any law has come to rest.
PLATEAU_WINDOWS = 20
#: The percentile of the errors over the teaching frames that defines the floor.
FLOOR_PERCENTILE = 95.0


@dataclass(frozen=True)
class NoiseFloor:
    """The errors measured at the taught pose: Σ‖u̲−u̲*‖, Σ‖h̲−h̲*‖ and |s − s*| [px], over ``frames`` frames."""

    orientation: float
    image: float
    laser_px: float
    frames: int

    def as_dict(self) -> dict[str, float | int]:
        """For the summary JSON."""
        return dataclasses.asdict(self)


_TOLERANCE_FIELDS = {"orientation": Spec("float", low=0.0, open_low=True),
                     "image": Spec("float", low=0.0, open_low=True),
                     "laser_px": Spec("float", low=0.0, open_low=True, unit="px"),
                     "settle_steps": Spec("int", low=1)}


@dataclass(frozen=True)
class Tolerances:
    """Convergence thresholds on the measured errors: Σ‖u̲−u̲*‖, Σ‖h̲−h̲*‖ and |s − s*| [px]: their median over
    ``settle_steps`` consecutive cycles must be within these, and no cycle beyond ``TOLERANCE_FACTOR`` times."""

    orientation: float = 1e-9
    image: float = 1e-9
    laser_px: float = 1e-6
    settle_steps: int = 10

    def __post_init__(self) -> None:
        check_fields(self, _TOLERANCE_FIELDS, ScenarioError)

    def as_dict(self) -> dict[str, float | int]:
        """For the summary JSON."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class StopOverrides:
    """Tolerances and latches a scenario sets itself (None: from the noise floor)."""

    orientation: float | None = None  #: tolerance on Σ‖u̲−u̲*‖
    image: float | None = None  #: tolerance on Σ‖h̲−h̲*‖
    laser_px: float | None = None  #: tolerance on |s − s*| [px]
    translation_threshold: float | None = None  #: T_Ω of eq (40)
    depth_threshold: float | None = None  #: the partial-pose error that starts depth control


def mean_features(frames: LineFeatures) -> LineFeatures:
    """The average of N frames (leading axis) of one run's features, unit vectors renormalised: the taught
    reference, less noisy than any single frame."""
    return LineFeatures(h=normalize(nanmean(frames.h)), u=normalize(nanmean(frames.u)),
                        junction=normalize(nanmean(frames.junction)), laser=nanmean(frames.laser))


def nanmean(values: Array) -> Array:
    """The mean over the leading axis ignoring NaN; NaN (without a warning) where every value is NaN."""
    values = np.asarray(values, dtype=float)
    count = np.isfinite(values).sum(0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, np.nansum(values, 0) / count, np.nan)


def laser_residuals(displacements_m: Array, s_px: Array) -> Array:
    """Residuals [px] of the laser coordinate over the teaching motion about a smooth model of it: s is
    affine in the displacement to first order (eq 51) and curves smoothly (ṡ ∝ 1/z², Prop. 4), so a cubic
    takes the model out over the few millimetres of the motion and leaves the measurement's own error. Empty
    when a spot was not seen."""
    s = np.asarray(s_px, dtype=float)
    if s.size < 6 or not np.all(np.isfinite(s)):
        return np.zeros(0)
    return s - np.polyval(np.polyfit(displacements_m, s, 3), displacements_m)


def noise_floor(frames: LineFeatures, reference: LineFeatures, laser_residuals_px: Array) -> NoiseFloor:
    """The floor from N frames (leading axis) whose true features are ``reference``'s (one for all, or one per
    frame), and the residuals [px] of s about its fit over the teaching motion (eq 51)."""
    errors = feature_errors(frames, reference)
    laser = np.concatenate([np.atleast_1d(errors.laser_px), np.abs(np.ravel(laser_residuals_px))])

    def percentile(values: Array) -> float:
        finite = np.asarray(values)[np.isfinite(values)]
        return float(np.percentile(finite, FLOOR_PERCENTILE)) if finite.size else 0.0

    return NoiseFloor(percentile(errors.orientation), percentile(errors.image), percentile(laser),
                      int(np.shape(frames.h)[0]))


def teaching_floor(still: LineFeatures, motion: LineFeatures, turned: LineFeatures, rotations: Array,
                   reference: LineFeatures, laser_residuals_px: Array) -> NoiseFloor:
    """The floor over teaching's three kinds of frame (each with a leading axis), every frame against what it
    should have measured: the ``reference`` (one run's features) for the still and the motion frames (the
    motion's s only through its residuals about the fit, eq 51), the reference turned by ``rotations``
    (N, 3, 3) for the turned frames (:func:`vs_lines.geometry.features.turned_features`)."""
    untouched = len(still.h) + len(motion.h)  # frames whose truth is the reference itself
    expected = turned_features(reference, rotations)

    def joined(name: str) -> Array:
        return np.concatenate([getattr(still, name), getattr(motion, name), getattr(turned, name)])

    def truth(name: str) -> Array:
        value = np.asarray(getattr(reference, name))
        return np.concatenate([np.broadcast_to(value, (untouched,) + value.shape), getattr(expected, name)])

    frames = LineFeatures(joined("h"), joined("u"), joined("junction"),
                          np.concatenate([still.laser, np.full(len(motion.h) + len(turned.h), np.nan)]))
    references = LineFeatures(truth("h"), truth("u"), truth("junction"), truth("laser"))
    return noise_floor(frames, references, laser_residuals_px)


def tolerances_from_floor(floor: NoiseFloor, resolution: Tolerances, given: StopOverrides,
                          settle_steps: int, smoothing: float = 0.0) -> Tolerances:
    """The stop rule's tolerances: those ``given`` (a scenario's, None where not set), else the floor, never
    below the plant's ``resolution``; with the features smoothed by factor ``smoothing`` (α, 0: none) the floor
    is that of the filter's output, :func:`~vs_lines.loop.smoothing.noise_factor` of the frames'."""
    factor = noise_factor(smoothing)

    def pick(name: str, floor_value: float) -> float:
        value = getattr(given, name)
        return float(value) if value is not None else max(factor * floor_value, getattr(resolution, name))

    return Tolerances(pick("orientation", floor.orientation), pick("image", floor.image),
                      pick("laser_px", floor.laser_px), settle_steps)


def schedule_from_floor(schedule: ScheduleConfig, floor: NoiseFloor, given: StopOverrides) -> ScheduleConfig:
    """The schedule with its latches at least ``LATCH_FACTOR`` floors where a scenario did not set them
    (``schedule`` holds the design defaults, e.g. T_Ω = 1e-3 of an ideal camera)."""
    translation, depth = given.translation_threshold, given.depth_threshold
    return dataclasses.replace(
        schedule,
        translation_threshold=translation if translation is not None else max(
            schedule.translation_threshold, LATCH_FACTOR * floor.orientation),
        depth_threshold=depth if depth is not None else max(
            schedule.depth_threshold, LATCH_FACTOR * (floor.orientation + floor.image)),
    )


class Settling:
    """Tells, cycle by cycle, which of B runs have settled within their tolerances (see the module's rule).

    A law that leaves a DoF free (``free``, e.g. line IBVS and the depth along u̲_l) comes to rest where the
    taught pose's floor need not hold: farther away the image is smaller and the same vision noisier. For it
    a run has also settled when its errors have stopped falling near the floor: over the last ``settle_steps``
    cycles their median is within ``LATCH_FACTOR`` floors and not below the median of the ``settle_steps``
    before (no progress left to make), and no cycle exceeded ``LATCH_FACTOR × TOLERANCE_FACTOR`` floors.
    Every law has also settled at such a plateau once it has lasted ``PLATEAU_WINDOWS`` windows; ``at_rest``
    (B,) tells, after each update, which runs settled only by one of these two rest rules.

    Args:
        tolerances: the floor-level bounds and the window length ``settle_steps``.
        controls: the errors that count (fields of :class:`FeatureErrors`).
        batch: B.
        free: the law leaves a DoF free (the stationary rule above applies too).
    """

    def __init__(self, tolerances: Tolerances, controls: tuple[str, ...], batch: int, free: bool = False) -> None:
        self.controls, self.free = controls, free
        self.bound = np.array([getattr(tolerances, name) for name in controls])
        self.steps = tolerances.settle_steps
        self.window = np.full(((2 if free else 1) * self.steps, batch, len(controls)), np.inf)
        self.cycles = 0
        self.near = np.zeros(batch, dtype=int)  #: cycles on end with every window median within LATCH floors
        self.at_rest = np.zeros(batch, dtype=bool)

    def update(self, errors: FeatureErrors, complete: Array) -> Array:
        """Add this cycle's errors ((B,) each; ``complete`` (B,) False where nothing was measured); (B,) True
        where the last ``settle_steps`` cycles have settled."""
        values = np.stack([np.asarray(getattr(errors, name), dtype=float) for name in self.controls], -1)
        values = np.where(complete[:, None] & ~np.isnan(values), values, np.inf)
        self.window[self.cycles % len(self.window)] = values
        self.cycles += 1
        if self.free:
            newest = (self.cycles - 1 - np.arange(len(self.window))) % len(self.window)  # newest first
            median, largest = _median_and_max(self.window[newest[:self.steps]])
        else:  # the whole window is the recent one: its order does not matter
            median, largest = _median_and_max(self.window)
        settled = ((median <= self.bound) & (largest <= TOLERANCE_FACTOR * self.bound)).all(-1)
        near = ((median <= LATCH_FACTOR * self.bound)
                & (largest <= LATCH_FACTOR * TOLERANCE_FACTOR * self.bound)).all(-1)
        self.near = np.where(near, self.near + 1, 0)
        resting = self.near >= PLATEAU_WINDOWS * self.steps
        if self.free:
            before, _ = _median_and_max(self.window[newest[self.steps:]])
            resting |= near & (median >= before).all(-1) & np.isfinite(before).all(-1)
        self.at_rest = resting & ~settled
        return np.asarray(settled | resting)


def _median_and_max(window: Array) -> tuple[Array, Array]:
    """The median and the maximum over N of a window (N, B, k) (from one sort: np.median costs 10× more)."""
    ordered = np.sort(window, axis=0)
    n = len(ordered)
    return 0.5 * (ordered[(n - 1) // 2] + ordered[n // 2]), ordered[-1]
