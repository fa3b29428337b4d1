"""The stated accuracy of a run: a bound, at 95 % confidence, on how far the camera (and the torch tip) ended
from the taught pose, derived from what the run measured and never from ground truth.

The pose error δx = (v, ω) [m, rad] of the camera against the taught pose (T = T* exp(δx), camera frame) and
the measured features are tied, to first order at the goal, by the features' sensitivity to the pose

    e = J δx + n − n*,

where e stacks, for each image line i, the two components of h̲_i − h̲_i* on a basis of the plane orthogonal
to h̲_i* (eq 16's interpretation planes; :func:`tangent_basis`), and, where the law controls the depth, s − s*
[px] (§4.2, eq 51); n is the current frame's measurement error and n* that of the taught reference (the mean
of the still frames). J (m, 6) is computed once, by central differences of the features a model of the part
gives around the taught pose (:func:`pose_sensitivity`): the interaction matrices of the lines (eq 30) and
the laser's depth sensitivity (eq 51) stacked, with the spot's motion under every DoF.

Every frame of the last ``window`` cycles then estimates the *final* pose: y_k = G e_k + d_k, with G the
noise-weighted least-squares inverse of J and d_k the camera's motion from frame k to the end as the robot
itself knows it (its joint encoders through its kinematics, or the commands of an ideal camera: the plant's
``odometry``); so a window still moving towards the goal gives an unbiased estimate. The stated bounds are
percentiles of ‖ȳ + ε‖ with ε ~ N(0, C), chosen so that the translation, the rotation (and the torch tip's)
bounds hold together with 95 % confidence (each at 1 − 5 %/k for k bounds, Bonferroni):

- C_window: the spread of the y_k over the window (its own measurement noise, the arm's jitter) over the
  number of frames, pooled with the teaching frames' temporal noise;
- C_reference: the teaching still frames' temporal noise over their number (the reference's own error);
- C_systematic: what does not average over frames: the teaching frames against their truth (the small
  turns that sample the render's quantisation, the motion along the view line) beyond their temporal noise,
  and, where the plant takes them (the cell), what small known motions along the estimate's weakest direction
  fail to show in it (:func:`unresolved_covariance`: an imaging that does not resolve them).

What the images cannot see is outside the bound and named in ``excludes``: the intrinsics' and the hand-eye
calibration's errors (the taught image comes from the same camera, so the camera still reaches the taught pose
and only the torch is off), the part model's error. A DoF the law leaves free has no bound (``None``).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from vs_lines.geometry.features import LineFeatures, turned_features
from vs_lines.geometry.se3 import se3_exp, so3_log
from vs_lines.geometry.vectors import Array, cross, normalize
from vs_lines.loop.floor import mean_features, nanmean

#: The confidence of every stated bound.
CONFIDENCE = 0.95
#: What the bound is computed from.
SOURCE = "settle_window+teaching"
#: What the images cannot see and the bound therefore leaves out.
EXCLUDES = ("calibration", "hand_eye", "part_model")
#: Frames at most in the final window [cycles] (2 s at 50 Hz: twice the default time constant).
WINDOW = 100
#: Frames the final window has at least before a run may end.
MIN_WINDOW = 10
#: A frame of the window farther than this from the final pose (by the robot's own motion) is left out: the
#: first-order model of the features holds near the goal only [m], [rad].
MAX_WINDOW_MOTION = (5e-3, math.radians(0.5))
#: The accuracy part of the stop rule judges the settled runs every this many cycles (a bound costs more than
#: the rest of a kinematic cycle; the settle window is 10 cycles).
JUDGE_EVERY = 5
#: Cycles over which the terminal correction moves the camera by the window's estimate of its offset.
CORRECTION_CYCLES = 5
#: Step of the central differences of :func:`pose_sensitivity` [m, rad].
SENSITIVITY_STEP = 1e-6
#: Relative eigenvalue below which the pseudo-inverse of the normal equations JᵀWJ (6, 6) truncates, in G's
#: weighted least squares. Not the IBVS one (:data:`vs_lines.control.ibvs.IBVS_RCOND`, on a feature matrix L):
#: the eigenvalues of JᵀWJ are the squares of the weighted J's singular values, so this truncates those below
#: ≈ 3e-5 of the largest: a direction the features do not see (the DoF a law leaves free).
NORMAL_RCOND = 1e-9
#: Standard normal draws (fixed, so a bound is a deterministic function of what the run measured) from which
#: the percentile of a norm under a Gaussian is read.
_DRAWS = np.random.default_rng(20261219).standard_normal((4000, 6))


def tangent_basis(h_star: Array) -> Array:
    """(..., n, 2, 3) two unit vectors orthogonal to each unit h̲_i* (..., n, 3) and to each other."""
    h = np.asarray(h_star, dtype=float)
    helper = np.where(np.abs(h[..., :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    a = normalize(cross(h, helper))
    return np.stack([a, cross(h, a)], -2)


def error_vector(features: LineFeatures, reference: LineFeatures, basis: Array, laser: bool) -> Array:
    """e (..., m): the components of h̲_i − h̲_i* on ``basis`` (n, 2, 3), line by line, then s − s* [px] when
    ``laser``; m = 2n (+ 1)."""
    dh = np.asarray(features.h) - np.asarray(reference.h)
    lines = np.einsum("...nj,nkj->...nk", dh, basis).reshape(dh.shape[:-2] + (-1,))
    if not laser:
        return lines
    s = np.asarray(features.laser, dtype=float) - np.asarray(reference.laser, dtype=float)
    return np.concatenate([lines, s[..., None]], -1)


def feature_labels(n_lines: int, laser: bool) -> tuple[str, ...]:
    """The names of e's components, for the summary's ``limited_by``."""
    return tuple(f"line {i} ({part})" for i in range(n_lines) for part in ("a", "b")) + (("laser s",) if laser
                                                                                          else ())


def pose_sensitivity(features_at: Callable[[Array], LineFeatures], T_goal: Array, reference: LineFeatures,
                     basis: Array, laser: bool, step: float = SENSITIVITY_STEP) -> Array:
    """J (m, 6) = ∂e/∂δx at the goal, δx = (v, ω) the camera's displacement in its own frame (T = T_goal
    exp(δx)), by central differences of ``features_at`` (poses (N, 4, 4) → features) [1/m, 1/rad]."""
    steps = np.concatenate([np.eye(6), -np.eye(6)]) * step
    poses = np.asarray(T_goal) @ se3_exp(steps)
    e = error_vector(features_at(poses), reference, basis, laser)
    return ((e[:6] - e[6:]) / (2.0 * step)).T


@dataclass(frozen=True)
class AccuracyModel:
    """What teaching fixes of the bound: the estimator and the noise it cannot average away.

    Attributes:
        G: (6, m) the noise-weighted least-squares inverse of J (zero rows for a free DoF).
        labels: the names of e's m components.
        reference_cov: (6, 6) covariance of G n*, the taught reference's own error [m², rad²].
        systematic_cov: (6, 6) covariance of what does not average over frames [m², rad²].
        frame_cov: (6, 6) covariance of one frame's G n (teaching's temporal noise) [m², rad²].
        frame_count: the still frames it was measured on.
        feature_var: (m,) each component's variance (temporal + systematic) [as e].
        free_translation: the law leaves a translation free (the translation bound is None).
        free: what the law leaves free, in words.
        tcp_camera: (3,) the torch tip in the camera frame [m], or None (no torch).
    """

    G: Array
    labels: tuple[str, ...]
    reference_cov: Array
    systematic_cov: Array
    frame_cov: Array
    frame_count: int
    feature_var: Array
    free_translation: bool = False
    free: str = ""
    tcp_camera: Array | None = None
    resolution_cov: Array | float = 0.0  #: (6, 6) the part of ``systematic_cov`` that is the plant's resolution
    unresolved_cov: Array | float = 0.0  #: (6, 6) the part of ``systematic_cov`` the small-motion probe found

    @property
    def window_needed(self) -> int:
        """Frames the final window needs before a run may end: as many as make its average's part of the
        bound no larger than the part no window removes (one frame's temporal variance over the reference's
        and the systematic one), at least :data:`MIN_WINDOW`, at most :data:`WINDOW`. What the probe found
        unresolved is left out: servoing on, the loop still creeps through it (the features respond weakly)."""
        floor = float(np.trace(self.reference_cov + self.systematic_cov - self.unresolved_cov))
        frame = float(np.trace(self.frame_cov))
        needed = frame / floor if floor > 0 else (WINDOW if frame > 0 else MIN_WINDOW)
        return int(np.clip(math.ceil(needed), MIN_WINDOW, WINDOW))


#: A systematic variance is counted only where the frames' mean square exceeds the temporal variance by this
#: many standard errors of that difference (the mean square of K frames of pure noise scatters by √(2/K) of
#: the variance): noise alone must not pass for an error that no averaging removes.
SYSTEMATIC_SIGNIFICANCE = 3.0


def noise_covariances(still: Array, others: Array) -> tuple[Array, Array]:
    """Teaching's feature noise: the temporal covariance (m, m) of the still frames' error vectors (N, m)
    about their mean, and the systematic variances (m,): the mean square of every teaching frame's error
    against its truth (``others`` (K, m), NaN where a component is not known for a frame, and the still
    frames) beyond the temporal variance, where significantly so (:data:`SYSTEMATIC_SIGNIFICANCE`)."""
    still = np.asarray(still, dtype=float)
    m = still.shape[1]
    temporal = np.cov(still, rowvar=False, ddof=1).reshape(m, m) if len(still) > 1 else np.zeros((m, m))
    frames = np.concatenate([still - still.mean(0), np.asarray(others, dtype=float).reshape(-1, m)])
    counts = np.isfinite(frames).sum(0)
    square = np.nan_to_num(nanmean(frames**2)) if len(frames) else np.zeros(m)
    excess = square - np.diag(temporal)
    scatter = SYSTEMATIC_SIGNIFICANCE * np.diag(temporal) * np.sqrt(2.0 / np.maximum(counts, 1))
    return temporal, np.where(excess > scatter, excess, 0.0)


def accuracy_model(J: Array, still: Array, others: Array, labels: tuple[str, ...], free: str = "",
                   tcp_camera: Array | None = None, resolution: Array | float = 0.0) -> AccuracyModel:
    """The bound's model from J (m, 6), the still frames' error vectors (N, m) and the other teaching frames'
    (K, m; NaN where unknown); a ``free`` law leaves the translation along the lines' common view line free.
    ``resolution`` (m,) is what the plant resolves of each component (an ideal simulator's rounding): an error
    that no averaging removes, however noise-free the frames."""
    temporal, systematic = noise_covariances(still, others)
    resolved = np.broadcast_to(np.asarray(resolution, dtype=float) ** 2, systematic.shape)
    systematic = systematic + resolved
    variance = np.diag(temporal) + systematic
    floor = 1e-12 * max(float(variance.max(initial=0.0)), 1e-30)  # a noise-free component still has a weight
    W = 1.0 / np.maximum(variance, floor)
    normal = J.T @ (W[:, None] * J)
    G = np.linalg.pinv(normal, rcond=NORMAL_RCOND, hermitian=True) @ (J.T * W)
    frame_cov = G @ temporal @ G.T
    return AccuracyModel(G, labels, frame_cov / len(still), G @ np.diag(systematic) @ G.T, frame_cov, len(still),
                         variance, bool(free), free, None if tcp_camera is None else np.asarray(tcp_camera, float),
                         G @ np.diag(resolved) @ G.T)


@dataclass(frozen=True)
class Accuracy:
    """A run's stated accuracy (per run of a batch: arrays (B,)); None where a DoF is free.

    Attributes:
        translation_m, rotation_deg: 95 % bounds on the camera's pose error against the taught pose.
        tcp_translation_m: 95 % bound on the torch tip's position error, or None without a torch.
        offset: (B, 6) the estimated final displacement ȳ [m, rad].
        noise_translation_m, noise_rotation_deg: the bounds' part that more servoing cannot remove (ε alone).
        floor_translation_m, floor_rotation_deg: the part no window can remove (reference and systematic).
        window_translation_m, window_rotation_deg: the window average's own part (with the resolution): the
            error a correction by −ȳ adds beyond the reference's.
        frames: (B,) frames in the window.
        limited_by: (B,) what limits the translation bound, in words.
    """

    translation_m: Array
    rotation_deg: Array
    tcp_translation_m: Array | None
    offset: Array
    noise_translation_m: Array
    noise_rotation_deg: Array
    floor_translation_m: Array
    floor_rotation_deg: Array
    window_translation_m: Array
    window_rotation_deg: Array
    frames: Array
    limited_by: Array
    covariance: Array  #: (B, 6, 6) of ε, the estimate's error [m², rad²]
    free_translation: bool = False
    free: str = ""

    def as_dict(self, run: int = 0) -> dict[str, Any]:
        """The summary's ``accuracy`` block for run ``run``."""
        def value(array: Array | None, free: bool = False) -> float | None:
            if array is None or free:
                return None
            x = float(np.asarray(array)[run])
            return x if math.isfinite(x) else None

        block: dict[str, Any] = {
            "translation_m": value(self.translation_m, self.free_translation),
            "rotation_deg": value(self.rotation_deg),
            "confidence": CONFIDENCE, "source": SOURCE, "excludes": list(EXCLUDES),
            "free": self.free, "frames": int(self.frames[run]), "limited_by": str(self.limited_by[run]),
        }
        if self.tcp_translation_m is not None:
            block["tcp_translation_m"] = value(self.tcp_translation_m, self.free_translation)
        return block


def unknown_accuracy(reason: str, tcp: bool = False, free: str = "") -> dict[str, Any]:
    """The ``accuracy`` block of a run that measured nothing to bound its pose by (every bound None)."""
    block: dict[str, Any] = {"translation_m": None, "rotation_deg": None, "confidence": CONFIDENCE,
                             "source": SOURCE, "excludes": list(EXCLUDES), "free": free, "frames": 0,
                             "limited_by": reason}
    if tcp:
        block["tcp_translation_m"] = None
    return block


def accuracy_block(accuracy: Accuracy | None, run: int = 0, reason: str = "", tcp: bool = False,
                   free: str = "") -> dict[str, Any]:
    """The summary's ``accuracy`` block of run ``run``, or the block of a run with nothing to bound its pose by
    (``reason``, in words) where there is no ``accuracy``."""
    if accuracy is not None:
        return accuracy.as_dict(run)
    return unknown_accuracy(reason or "teaching kept no frames to bound the pose by", tcp, free)


def norm_percentile(mean: Array, cov: Array, tcp: Array | None = None) -> tuple[Array, Array, Array | None]:
    """Bounds on ‖t‖ [m], ‖r‖ [deg] and ‖t + r × p_tcp‖ [m] for x = (t, r) ~ N(mean, cov) (means (B, 6),
    covariances (B, 6, 6)) that hold together with :data:`CONFIDENCE`: each the percentile 1 − (1 − CONFIDENCE)/k
    of its norm for the k bounds stated (Bonferroni), read off fixed normal draws."""
    values, vectors = np.linalg.eigh(0.5 * (cov + np.swapaxes(cov, -1, -2)))
    root = vectors * np.sqrt(np.maximum(values, 0.0))[..., None, :]
    x = mean[:, None, :] + _DRAWS @ np.swapaxes(root, -1, -2)  # (B, S, 6)
    share = 1.0 - (1.0 - CONFIDENCE) / (2 if tcp is None else 3)  # the bounds hold together (Bonferroni)
    translation = _quantile_of_norm(x[..., :3], share)
    rotation = np.degrees(_quantile_of_norm(x[..., 3:], share))
    tip = None if tcp is None else _quantile_of_norm(x[..., :3] + cross(x[..., 3:], tcp), share)
    return translation, rotation, tip


def _quantile_of_norm(vectors: Array, share: float) -> Array:
    """The ``share`` quantile over the draws (axis −2) of the vectors' norms (a partition, not a sort)."""
    square = np.einsum("...i,...i->...", vectors, vectors)
    k = min(int(math.ceil(share * square.shape[-1])) - 1, square.shape[-1] - 1)
    return np.sqrt(np.partition(square, k, axis=-1)[..., k])


def limiting(model: AccuracyModel, cov: Array) -> str:
    """What limits a translation bound of covariance ``cov`` (6, 6): its widest direction (camera frame) and
    the feature whose noise contributes most to it."""
    values, vectors = np.linalg.eigh(cov[:3, :3])
    axis = vectors[:, -1] * np.sign(vectors[np.argmax(np.abs(vectors[:, -1])), -1])
    share = (axis @ model.G[:3]) ** 2 * model.feature_var
    if not np.isfinite(share).all() or share.sum() <= 0:
        return "nothing measured limits it"
    feature = model.labels[int(np.argmax(share))]
    return (f"translation along ({axis[0]:+.2f}, {axis[1]:+.2f}, {axis[2]:+.2f}) (camera frame, "
            f"σ {1e3 * math.sqrt(max(values[-1], 0.0)):.3g} mm), mostly from the noise of {feature}")


class AccuracyMeter:
    """Keeps, for B runs, the last :data:`WINDOW` frames' estimates of the final pose and states the bound.

    Args:
        model: what teaching fixed.
        reference: the taught features (a batch of one, or (B, ...)).
        basis: (n, 2, 3) the tangent basis of the taught h̲_i*.
        laser: e has s − s*.
        batch: B.
        latency: cycles from a frame being taken to its measurement (the pose it shows is that many cycles old).
    """

    def __init__(self, model: AccuracyModel, reference: LineFeatures, basis: Array, laser: bool, batch: int,
                 latency: int = 0) -> None:
        self.model, self.reference, self.basis, self.laser = model, reference, basis, laser
        self.batch, self.latency = batch, int(latency)
        self.estimates = np.full((WINDOW, batch, 6), np.nan)  #: G e_k of each frame
        self.poses = np.full((WINDOW, batch, 4, 4), np.nan)  #: the odometry pose the frame shows
        self.odometry: list[Array] = []  #: the last latency + 1 odometry poses, newest last
        self.count = np.zeros(batch, dtype=int)

    def add(self, features: LineFeatures, complete: Array, odometry: Array, running: Array) -> None:
        """This cycle's raw measured features (B, ...), which runs measured them whole, the odometry poses
        (B, 4, 4) at this cycle and which runs still run (only theirs are kept)."""
        self.odometry.append(np.asarray(odometry, dtype=float))
        del self.odometry[: -(self.latency + 1)]
        shown = self.odometry[0]
        e = error_vector(features, self.reference, self.basis, self.laser)
        keep = np.flatnonzero(np.asarray(running) & np.asarray(complete) & np.isfinite(e).all(-1))
        if keep.size == 0:
            return
        slot = self.count[keep] % WINDOW
        self.estimates[slot, keep] = e[keep] @ self.model.G.T
        self.poses[slot, keep] = shown[keep]
        self.count[keep] += 1

    def state(self, odometry: Array, runs: Array | None = None) -> Accuracy:
        """The stated accuracy of every run (or of ``runs``, indices) with the camera now at ``odometry``
        (B, 4, 4)."""
        runs = np.arange(self.batch) if runs is None else np.asarray(runs)
        now = np.asarray(odometry, dtype=float)[runs]
        poses, estimates = self.poses[:, runs], self.estimates[:, runs]
        relative = np.swapaxes(poses[..., :3, :3], -1, -2)
        with np.errstate(invalid="ignore"):
            d_t = (relative @ (now[None, :, :3, 3] - poses[..., :3, 3])[..., None])[..., 0]
            d_r = so3_log(np.nan_to_num(relative @ now[None, :, :3, :3]))
            y = estimates + np.concatenate([d_t, d_r], -1)
            near = (np.linalg.norm(d_t, axis=-1) <= MAX_WINDOW_MOTION[0]) & (
                np.linalg.norm(d_r, axis=-1) <= MAX_WINDOW_MOTION[1]) & np.isfinite(y).all(-1)
        frames = near.sum(0)
        weights = near[..., None].astype(float)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = np.where(frames[:, None] > 0, (np.nan_to_num(y) * weights).sum(0) / frames[:, None], np.nan)
            centred = np.where(near[..., None], np.nan_to_num(y) - np.nan_to_num(mean), 0.0)
            spread = np.einsum("wbi,wbj->bij", centred, centred)
        m = self.model
        prior = max(m.frame_count - 1, 0)
        pooled = (prior * m.frame_cov + spread) / np.maximum(prior + frames - 1, 1)[:, None, None]
        window = pooled / np.maximum(frames, 1)[:, None, None]
        mean = np.where(np.isfinite(mean), mean, 0.0)
        floor = np.broadcast_to(m.reference_cov + m.systematic_cov, window.shape)
        noise = window + floor
        translation, rotation, tcp = norm_percentile(mean, noise, m.tcp_camera)
        zero = np.zeros_like(mean)
        noise_t, noise_r, _ = norm_percentile(zero, noise)
        floor_t, floor_r, _ = norm_percentile(zero, floor)
        window_t, window_r, _ = norm_percentile(zero, window + m.resolution_cov)
        unseen = frames == 0
        for array in (translation, rotation, noise_t, noise_r) + ((tcp,) if tcp is not None else ()):
            array[unseen] = np.nan
        limited = np.array([limiting(m, c) if f else "no frame near the goal was measured"
                            for c, f in zip(noise, frames, strict=True)], dtype=object)
        return Accuracy(translation, rotation, tcp, mean, noise_t, noise_r, floor_t, floor_r, window_t, window_r,
                        frames, limited, noise, m.free_translation, m.free)


@dataclass(frozen=True)
class Requirement:
    """The accuracy a run must state before it may end ``converged`` (None: no requirement on that part)."""

    translation_m: float | None = None
    rotation_deg: float | None = None

    @property
    def given(self) -> bool:
        """Whether anything is required."""
        return self.translation_m is not None or self.rotation_deg is not None

    def met(self, accuracy: Accuracy) -> Array:
        """(B,) True where the stated bounds are within the requirement (a free or unknown bound never is)."""
        ok = np.ones(len(accuracy.frames), dtype=bool)
        if self.translation_m is not None:
            ok &= (not accuracy.free_translation) & (np.nan_to_num(accuracy.translation_m, nan=np.inf)
                                                     <= self.translation_m)
        if self.rotation_deg is not None:
            ok &= np.nan_to_num(accuracy.rotation_deg, nan=np.inf) <= self.rotation_deg
        return ok

    def out_of_reach(self, accuracy: Accuracy) -> Array:
        """(B,) True where no more frames can bring the bound within the requirement: its floor (the taught
        reference's error and what does not average) is above it, or the law leaves the translation free."""
        hopeless = np.zeros(len(accuracy.frames), dtype=bool)
        if self.translation_m is not None:
            hopeless |= accuracy.free_translation | (accuracy.floor_translation_m > self.translation_m)
        if self.rotation_deg is not None:
            hopeless |= accuracy.floor_rotation_deg > self.rotation_deg
        return hopeless

    def describe(self, accuracy: Accuracy, run: int) -> str:
        """Why run ``run`` (an index into ``accuracy``) does not meet the requirement, in words."""
        if self.translation_m is not None and accuracy.free_translation:
            return f"a translation bound was required, but the law leaves {accuracy.free} free"
        stated = (f"{_mm(accuracy.translation_m[run])} / {float(accuracy.rotation_deg[run]):.3g}°")
        wanted = " / ".join(part for part in (
            None if self.translation_m is None else f"{1e3 * self.translation_m:.3g} mm",
            None if self.rotation_deg is None else f"{self.rotation_deg:.3g}°") if part)
        floor = f"{_mm(accuracy.floor_translation_m[run])} / {float(accuracy.floor_rotation_deg[run]):.3g}°"
        return (f"the stated accuracy {stated} stays above the required {wanted} (this camera's floor: {floor}); "
                f"limited by the {accuracy.limited_by[run]}")


def _mm(metres: float) -> str:
    return f"{1e3 * float(metres):.3g} mm"


class AccuracyGate:
    """The stop rule's accuracy part, for B runs: a run whose features have settled may end ``converged`` once
    its estimated offset is within the noise of its own bound (no correctable error left) or it has come to
    rest, and its bound is within the :class:`Requirement`; it ends ``accuracy_not_reached`` when it has
    settled and the bound's floor is above the requirement (or, at the step budget, when it had settled)."""

    def __init__(self, meter: AccuracyMeter, requirement: Requirement, dt: float) -> None:
        self.meter, self.requirement, self.dt = meter, requirement, dt
        self.settled_once = np.zeros(meter.batch, dtype=bool)
        self.correcting = np.zeros(meter.batch, dtype=int)  #: cycles of the terminal correction left
        self.correction = np.zeros((meter.batch, 6))  #: its screw [m/s, rad/s]
        self.cycle = 0

    def judge(self, settled: Array, at_rest: Array, odometry: Array) -> tuple[Array, Array, dict[int, str]]:
        """Of the ``settled`` runs (B,): which may end converged, which end accuracy_not_reached, and why
        those did (run → message)."""
        self.cycle += 1
        runs = np.flatnonzero(settled)
        converge, fail = np.zeros_like(settled), np.zeros_like(settled)
        if runs.size == 0 or self.cycle % JUDGE_EVERY:
            return converge, fail, {}
        self.settled_once[runs] = True
        accuracy = self.meter.state(odometry, runs)
        offset = accuracy.offset
        translated = accuracy.free_translation | (np.linalg.norm(offset[:, :3], axis=-1)
                                                  <= accuracy.noise_translation_m)
        turned = np.degrees(np.linalg.norm(offset[:, 3:], axis=-1)) <= accuracy.noise_rotation_deg
        averaged = accuracy.frames >= self.meter.model.window_needed
        done = (translated & turned & averaged) | np.asarray(at_rest)[runs]

        meets = self.requirement.met(accuracy)
        hopeless = done & ~meets & self.requirement.out_of_reach(accuracy)
        converge[runs] = done & meets
        fail[runs] = hopeless
        why = {int(run): self.requirement.describe(accuracy, i) for i, run in enumerate(runs) if hopeless[i]}
        significant = ((np.linalg.norm(offset[:, :3], axis=-1) > accuracy.window_translation_m)
                       | (np.degrees(np.linalg.norm(offset[:, 3:], axis=-1)) > accuracy.window_rotation_deg))
        return self._corrected(converge, runs, offset, significant & ~np.asarray(at_rest)[runs]), fail, why

    def _corrected(self, converge: Array, runs: Array, offset: Array, worth: Array) -> Array:
        """Runs that converge by their own estimate first move by −ȳ over :data:`CORRECTION_CYCLES` cycles
        (the terminal correction: the window's average, no longer one frame's noise, says where the camera
        is) where that is ``worth`` it (the offset is above the window average's own error, and the run did
        not settle by coming to rest above the taught floor, where ȳ holds the view's own bias). Returns the
        runs that end now."""
        ending = converge.copy()
        for i, run in enumerate(runs):
            if not converge[run] or not worth[i] or self.correcting[run] < 0:
                continue
            if self.correcting[run] == 0:
                self.correcting[run] = CORRECTION_CYCLES
                self.correction[run] = -offset[i] / (CORRECTION_CYCLES * self.dt)
            ending[run] = False
        return ending

    def steer(self, screw: Array, running: Array) -> Array:
        """The screws (B, 6) with the terminal correction in place of the law's where one is under way."""
        moving = np.asarray(running) & (self.correcting > 0)
        if not moving.any():
            return screw
        screw = np.where(moving[:, None], self.correction, screw)
        self.correcting[moving] -= 1
        self.correcting[moving & (self.correcting == 0)] = -1  # done: the next judgement may end the run
        return screw

    def at_budget(self, running: Array, odometry: Array) -> dict[int, str]:
        """At the step budget: the running runs that had settled but never stated the required accuracy."""
        runs = np.flatnonzero(np.asarray(running) & self.settled_once)
        if runs.size == 0 or not self.requirement.given:
            return {}
        accuracy = self.meter.state(odometry, runs)
        return {int(run): self.requirement.describe(accuracy, i) for i, run in enumerate(runs)}


@dataclass(frozen=True)
class AccuracySetup:
    """What the loop needs to state a bound: teaching's model, the taught features and their tangent basis,
    whether e has the laser's s, and what is required."""

    model: AccuracyModel
    reference: LineFeatures
    basis: Array
    laser: bool
    requirement: Requirement = Requirement()


#: Most still frames teaching takes (6 s at 50 Hz, once per taught pose): where the frames' temporal noise
#: rules (an ideal camera with pixel noise), the taught reference's error, which every run taught from it
#: shares, then adds a third of the variance the loop's own averaging leaves at rest ((2 − λ dt)/(λ dt) ≈ 99
#: cycles for λ = 1/s at 50 Hz).
MAX_STILL_FRAMES = 300
#: Teaching takes still frames until their mean's temporal variance is this share of the variance no
#: averaging removes (the render's quantisation the turns sample), or :data:`MAX_STILL_FRAMES`.
REFERENCE_SHARE = 1.0 / 3.0


def still_frames_needed(frames: TeachingFrames, laser: bool) -> int:
    """How many still frames teaching needs in all, from its frames so far (their still frames the first
    taken): as many as bring the reference's temporal variance, component by component, under
    :data:`REFERENCE_SHARE` of the systematic one (at least those taken, at most :data:`MAX_STILL_FRAMES`)."""
    taken = len(frames.still.h)
    reference = mean_features(frames.still)
    still, motion, turned = teaching_errors(frames, reference, tangent_basis(reference.h), laser)
    temporal, systematic = noise_covariances(still, np.concatenate([motion, turned]))
    noisy = np.diag(temporal) > 0
    if not noisy.any():
        return taken
    with np.errstate(divide="ignore"):
        ratio = np.max(np.diag(temporal)[noisy] / (REFERENCE_SHARE * systematic[noisy]))
    return int(np.clip(math.ceil(ratio), taken, MAX_STILL_FRAMES)) if math.isfinite(ratio) else MAX_STILL_FRAMES


#: The small-motion probe: teaching moves the camera by these multiples of one frame's σ along each principal
#: direction of its estimate, so that an imaging that does not resolve small motions in some direction (a
#: render's or a codec's quantisation: the response of the features to a motion that stays smaller than the
#: motion) is measured, not assumed away. Every direction: a run's final error may lie along any of them.
PROBE_AMPLITUDES = (-4.0, -1.5, 1.5, 4.0)
#: Frames averaged at each probed displacement (their mean's noise: a share 1/(4√6) ≈ 0.1 of the largest probe).
PROBE_FRAMES = 6
#: A probe reads its motion when its frames' estimate gives at least this share of it along it. While the
#: largest probes of a direction read less, teaching probes twice as far that way, both signs (at most
#: :data:`PROBE_DOUBLINGS` times): probes that all stay inside the motion the imaging does not resolve show
#: that it exists, not how far it reaches, and the bound must cover its whole extent.
PROBE_RESOLVED = 0.5
PROBE_DOUBLINGS = 4


@dataclass(frozen=True)
class Probes:
    """Frames at small known displacements of the camera from the taught pose: ``displacements`` (P, 6) δx
    [m, rad] (camera frame, T = T* exp(δx)) and their ``features`` (P, F, ...), F frames each."""

    displacements: Array
    features: LineFeatures


def probe_displacements(model: AccuracyModel, distance_m: float) -> Array:
    """(P, 6) the displacements to probe: :data:`PROBE_AMPLITUDES` times one frame's σ along each principal
    direction of its estimate's covariance (rotations weighed by the junction's ``distance_m``, so that a turn
    and the motion it gives at the part compare), the direction of largest variance first; a direction
    without variance is not probed (none at all: (0, 6))."""
    scale = np.diag([1.0, 1.0, 1.0, distance_m, distance_m, distance_m])
    values, vectors = np.linalg.eigh(scale @ (model.frame_cov + model.resolution_cov) @ scale)
    order = np.argsort(values)[::-1]
    order = order[values[order] > 1e-12 * max(float(values.max()), 0.0)] if values.max() > 0.0 else order[:0]
    steps = np.linalg.solve(scale, vectors[:, order] * np.sqrt(values[order])).T  # (K, 6), one σ each
    return (steps[:, None, :] * np.asarray(PROBE_AMPLITUDES)[None, :, None]).reshape(-1, 6)


def probe_groups(displacements: Array) -> Array:
    """(P,) the index of each probe's direction: probes along one line through the taught pose (any amplitude,
    either sign) share it, in the order the directions first appear."""
    d = np.asarray(displacements, dtype=float)
    units = d / np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-300)
    lines: list[Array] = []
    ids = np.empty(len(d), dtype=int)
    for j, unit in enumerate(units):
        match = [i for i, line in enumerate(lines) if abs(float(line @ unit)) > 1.0 - 1e-9]
        if not match:
            lines.append(unit)
        ids[j] = match[0] if match else len(lines) - 1
    return ids


def probe_readings(model: AccuracyModel, displacements: Array, e: Array) -> Array:
    """(P,) the share of each probe's known displacement d_j (P, 6) that the mean of its frames' estimates
    G e (``e`` (P, F, m), NaN where a frame saw nothing) reads along d_j; NaN for a probe without a frame."""
    frames: Array = np.all(np.isfinite(np.asarray(e, dtype=float)), axis=-1)
    counts: Array = frames.sum(-1)
    y = (np.nan_to_num(e) @ model.G.T * frames[..., None]).sum(1) / np.maximum(counts, 1)[:, None]
    d = np.asarray(displacements, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.einsum("pi,pi->p", y, d) / np.einsum("pi,pi->p", d, d)
    return np.where(counts > 0, share, np.nan)


def further_probes(displacements: Array, readings: Array) -> Array:
    """(2k, 6) the next probes: for each direction whose largest probes read on average less than
    :data:`PROBE_RESOLVED` of their motion, twice the largest, both signs; (0, 6) once every direction reads
    its motion (or saw nothing)."""
    d = np.asarray(displacements, dtype=float)
    groups = probe_groups(d)
    more: list[Array] = []
    for group in np.unique(groups):
        members = d[groups == group]
        norms = np.linalg.norm(members, axis=-1)
        read = readings[groups == group][norms >= (1.0 - 1e-9) * norms.max()]
        if np.isfinite(read).any() and np.nanmean(read) < PROBE_RESOLVED:
            step = 2.0 * members[int(np.argmax(norms))]
            more += [step, -step]
    return np.array(more).reshape(-1, 6)


def probe_errors(setup: AccuracySetup, features: LineFeatures) -> Array:
    """The probes' error vectors (P, F, m) against the taught reference, on its tangent basis."""
    r = setup.reference
    one = LineFeatures(r.h[0], r.u[0], r.junction[0], r.laser[0])
    return error_vector(features, one, setup.basis, setup.laser)


#: The chance that noise alone makes the probes report some unresolved motion (over every direction tested).
PROBE_FALSE_ALARM = 0.05


#: Draws of pure noise that set :func:`_noise_alone_quantile` (its 1 − 0.05/6 quantile to about 1 %).
NULL_SAMPLES = 20_000


@functools.lru_cache(maxsize=64)
def _noise_alone_quantile(draws: int, share: float) -> float:
    """The ``share`` quantile of the largest eigenvalue of the second moment of ``draws`` whitened noise
    vectors (6 standard normals each): what noise alone makes of a probe direction's misses, simulated once
    (a fixed seed, so the threshold is the same on every run)."""
    z = np.random.default_rng(0).standard_normal((NULL_SAMPLES, draws, 6))
    largest = np.linalg.eigvalsh(np.einsum("sni,snj->sij", z, z) / draws)[:, -1]
    return float(np.quantile(largest, share))


def unresolved_covariance(model: AccuracyModel, displacements: Array, e: Array) -> Array:
    """(6, 6) what the probes' estimates G ē_j miss of their known ``displacements`` d_j (P, 6), from their
    frames' error vectors ``e`` (P, F, m; NaN where a frame saw nothing): direction by direction
    (:func:`probe_groups`), the second moment of the misses beyond what their frames' noise and the
    reference's explain, summed over the directions: the motion this imaging does not resolve, which no
    averaging removes. A group's excess is kept only in the directions where, in the coordinates that whiten
    the noise, it exceeds what noise alone makes of the largest direction with a chance under
    :data:`PROBE_FALSE_ALARM` shared among the groups (:func:`_noise_alone_quantile`)."""
    frames: Array = np.all(np.isfinite(np.asarray(e, dtype=float)), axis=-1)  # (P, F)
    counts: Array = frames.sum(-1)
    y = np.nan_to_num(e) @ model.G.T * frames[..., None]
    missed = y.sum(1) / np.maximum(counts, 1)[:, None] - np.asarray(displacements, dtype=float)
    groups = probe_groups(displacements)
    tested = len(np.unique(groups))
    total = np.zeros((6, 6))
    for group in np.unique(groups):
        kept = (groups == group) & (counts > 0)
        n = int(kept.sum())
        if n < 2:
            continue
        noise = model.frame_cov * np.mean(1.0 / counts[kept]) + model.reference_cov
        second = missed[kept].T @ missed[kept] / n
        alarm = _noise_alone_quantile(n, 1.0 - PROBE_FALSE_ALARM / tested) - 1.0
        total += _excess_over_noise(second, noise, alarm)
    return total


def _excess_over_noise(second: Array, noise: Array, alarm: float) -> Array:
    """(6, 6) the part of a second moment ``second`` beyond ``noise`` in the directions where it exceeds it by
    more than ``alarm`` noise variances: in the coordinates that whiten the noise (so that a small excess in a
    quiet direction is not drowned by the noise of a loud one), mapped back."""
    values, vectors = np.linalg.eigh(0.5 * (noise + noise.T))
    values = np.maximum(values, 1e-12 * max(float(values.max()), 1e-300))
    root = (vectors * np.sqrt(values)) @ vectors.T  # noise^½
    whiten = (vectors / np.sqrt(values)) @ vectors.T  # noise^-½
    ratio, directions = np.linalg.eigh(whiten @ (0.5 * (second + second.T)) @ whiten)
    kept = np.where(ratio - 1.0 > alarm, ratio - 1.0, 0.0)
    return root @ (directions * kept) @ directions.T @ root


@dataclass(frozen=True)
class TeachingFrames:
    """Teaching's frames (leading axis each) as the accuracy model reads them: the camera held still, moved
    along the junction's view line (which keeps every h̲_i), turned by ``rotations`` (K, 3, 3) about its
    optical centre; and the residuals [px] of s about its fit over the motion (eq 51)."""

    still: LineFeatures
    motion: LineFeatures
    turned: LineFeatures
    rotations: Array
    laser_residuals: Array
    probes: Probes | None = None  #: the small-motion probe's frames, where the plant takes them


def teaching_errors(frames: TeachingFrames, reference: LineFeatures, basis: Array, laser: bool
                    ) -> tuple[Array, Array, Array]:
    """Error vectors against what each frame should measure: of the still frames (N, m) against their mean
    ``reference`` (one run's features), of the motion frames (M, m; the motion's s is its residual about the
    fit) and of the turned frames (K, m; NaN for s)."""
    still = error_vector(frames.still, reference, basis, laser)
    motion = error_vector(frames.motion, reference, basis, laser)
    if laser:
        residuals = np.full(len(motion), np.nan)
        residuals[: len(frames.laser_residuals)] = frames.laser_residuals
        motion[:, -1] = residuals
    turned = error_vector(frames.turned, turned_features(reference, frames.rotations), basis, laser)
    return still, motion, turned


def accuracy_setup(features_at: Callable[[Array], LineFeatures], T_goal: Array, reference: LineFeatures,
                   frames: TeachingFrames, laser: bool, free: str = "", tcp_camera: Array | None = None,
                   requirement: Requirement = Requirement(), resolution: tuple[float, float] = (0.0, 0.0)
                   ) -> AccuracySetup:
    """Everything the loop needs to state its runs' accuracy: from a model of the features around the taught
    pose ``T_goal`` (``features_at``: poses (N, 4, 4) → features, :func:`pose_sensitivity`), the taught
    ``reference`` (a batch of one) and teaching's frames; ``resolution`` is what the plant resolves of an
    image line's h̲ and of s [px]."""
    one = LineFeatures(reference.h[0], reference.u[0], reference.junction[0], reference.laser[0])
    basis = tangent_basis(one.h)
    J = pose_sensitivity(features_at, T_goal, one, basis, laser)
    still, motion, turned = teaching_errors(frames, one, basis, laser)
    floor = np.array([resolution[0]] * 2 * one.n_lines + ([resolution[1]] if laser else []))
    model = accuracy_model(J, still, np.concatenate([motion, turned]), feature_labels(one.n_lines, laser), free,
                           tcp_camera, floor)
    if frames.probes is not None and len(frames.probes.displacements):
        e = error_vector(frames.probes.features, one, basis, laser)
        unresolved = unresolved_covariance(model, frames.probes.displacements, e)
        model = dataclasses.replace(model, systematic_cov=model.systematic_cov + unresolved, unresolved_cov=unresolved)
    return AccuracySetup(model, reference, basis, laser, requirement)
