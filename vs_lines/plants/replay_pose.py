"""The camera's pose from one frame's features and a model of the part, and its stated accuracy, for a replay
(``vs-lines track``), where no robot tells how the camera moved.

Pose from lines: the pose T_part_camera whose model features (the part's lines seen by the vision's K, and
the laser spot's coordinate s along its learned image line, §4.2) match the measured ones, by Gauss–Newton on
the error vector of :mod:`vs_lines.loop.accuracy` (the components of h̲_i − h̲_i(T) on a basis of the plane
orthogonal to h̲_i(T), eq 16, and s − s(T), eq 51), each weighted by its measured noise:
δx = G e, T ← T exp(δx), with G the weighted least-squares inverse of J = ∂e/∂δx (central differences,
:func:`~vs_lines.loop.accuracy.pose_sensitivity`). Lines through one point fix the rotation and the view line
of the junction but not the distance along it (scaling the scene about the optical centre keeps every
interpretation plane): without the laser that DoF is free, G leaves it out and its bound is None.

Accuracy: the estimate's covariance G Σ Gᵀ, Σ the features' per-frame noise (diagonal, from the sequence
itself, about local quadratic fits at several time scales: :func:`sequence_noise`), propagated with the taught
frame's own to the pose relative to the taught one (first order, by central differences), and read as 95 %
bounds on the translation's and the rotation's norms that hold together
(:func:`~vs_lines.loop.accuracy.norm_percentile`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vs_lines.geometry.features import LineFeatures
from vs_lines.geometry.laser import LaserLine
from vs_lines.geometry.se3 import inverse, se3_exp, so3_log
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.observe import observe
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.loop.accuracy import error_vector, norm_percentile, pose_sensitivity, tangent_basis
from vs_lines.model.part import LineSet

#: Gauss–Newton: most iterations, and the step [m, rad] below which it has converged.
MAX_ITERATIONS = 30
CONVERGED_STEP = 1e-10
#: Relative singular value below which a direction of J is taken as unobserved (the free depth without laser).
FREE_RCOND = 1e-6
#: A frame's noise is measured on at least this many windows of frames (else its bound is None).
MIN_DIFFERENCES = 5
#: Half-widths of the windows of frames whose quadratic fits the noise is measured against, one per time
#: scale (the shortest, 17 frames, is twice a progressive renderer's 8-frame jitter cycle; the longest 129
#: frames, 2.6 s at 50 Hz).
HALF_WINDOWS = (8, 16, 32, 64)
#: MAD → standard deviation for a normal variable.
MAD_TO_SIGMA = 1.4826
#: Step of the central differences propagating the two poses' errors to the relative pose [m, rad].
PROPAGATION_STEP = 1e-6


@dataclass(frozen=True)
class PartView:
    """The model features of ``lines`` seen by ``camera`` (the vision's K, unbounded) with the laser ``pointer``
    and its learned image line (both None: no laser)."""

    lines: LineSet
    camera: IdealCamera
    pointer: LaserPointer | None
    laser_line: LaserLine | None

    @property
    def laser(self) -> bool:
        """Whether s is part of the error vector."""
        return self.pointer is not None and self.laser_line is not None

    def features(self, T_part_camera: Array) -> LineFeatures:
        """The model's features at camera poses (..., 4, 4) [T_part_camera]."""
        pointer = self.pointer or LaserPointer(np.zeros(3), np.array([0.0, 0.0, 1.0]))
        return observe(T_part_camera, self.lines, self.camera, pointer, self.laser_line).features


def first(features: LineFeatures) -> LineFeatures:
    """The first of a batch of features."""
    return LineFeatures(*(np.asarray(getattr(features, name))[0] for name in ("h", "u", "junction", "laser")))


class PoseEstimate(NamedTuple):
    """One frame's pose: T_part_camera (4, 4), the weighted inverse G (6, m) at it, whether it converged, and
    the fit's χ² = Σ r_j² / σ_j² of what no pose explains (the lines' common point, the model's mismatch)."""

    T_part_camera: Array
    G: Array
    converged: bool
    iterations: int
    chi2: float = math.nan


def weighted_inverse(J: Array, variance: Array) -> Array:
    """G (6, m) = (Jᵀ W J)⁺ Jᵀ W, W = diag(1/variance): the weighted least-squares inverse, with the directions
    J does not observe (relative singular value < :data:`FREE_RCOND`) left out."""
    W = 1.0 / np.asarray(variance, dtype=float)
    root = J * np.sqrt(W)[:, None]
    return np.linalg.pinv(root, rcond=FREE_RCOND) * np.sqrt(W)[None, :]


def estimate_pose(view: PartView, measured: LineFeatures, T_start: Array, variance: Array) -> PoseEstimate:
    """The pose (T_part_camera) whose model features match ``measured`` (one frame: h (n, 3), s), from
    ``T_start``, each error component weighted by 1/``variance`` (m,)."""
    T = np.asarray(T_start, dtype=float)
    G = np.zeros((6, len(variance)))
    for iteration in range(1, MAX_ITERATIONS + 1):
        model = first(view.features(T[None]))
        basis = tangent_basis(model.h)
        e = error_vector(measured, model, basis, view.laser)
        J = pose_sensitivity(view.features, T, model, basis, view.laser)
        if not (np.isfinite(e).all() and np.isfinite(J).all()):
            return PoseEstimate(T, G, False, iteration)
        G = weighted_inverse(J, variance)
        step = G @ e
        T = T @ se3_exp(step)
        if np.linalg.norm(step) < CONVERGED_STEP:
            residual = e - J @ step
            return PoseEstimate(T, G, True, iteration, float(np.sum(residual**2 / variance)))
    return PoseEstimate(T, G, False, MAX_ITERATIONS)


def relative_pose(T_part_taught: Array, T_part_camera: Array) -> tuple[Array, Array]:
    """The camera's pose in the taught camera's frame: translation [m] and rotation vector [rad] (3,) each."""
    T = inverse(T_part_taught) @ T_part_camera
    return T[:3, 3], so3_log(T[:3, :3])


def relative_covariance(T_taught: Array, T_current: Array, taught_G: Array, current_G: Array,
                        variance: Array) -> Array:
    """(6, 6) covariance of (translation, rotation vector) of :func:`relative_pose` [m², rad²] from the two
    estimates' errors δx (T_true = T exp(δx); each of covariance G Σ Gᵀ, Σ = diag(``variance``), the frames'
    noise independent), to first order by central differences."""
    cov = np.zeros((12, 12))
    cov[:6, :6] = taught_G @ (np.asarray(variance)[:, None] * taught_G.T)
    cov[6:, 6:] = current_G @ (np.asarray(variance)[:, None] * current_G.T)
    jac = np.zeros((6, 12))
    for j in range(12):
        step = np.zeros(12)
        step[j] = PROPAGATION_STEP
        jac[:, j] = (_relative_vector(T_taught, T_current, step)
                     - _relative_vector(T_taught, T_current, -step)) / (2.0 * PROPAGATION_STEP)
    return jac @ cov @ jac.T


def _relative_vector(T_taught: Array, T_current: Array, step: Array) -> Array:
    t, r = relative_pose(T_taught @ se3_exp(step[:6]), T_current @ se3_exp(step[6:]))
    return np.concatenate([t, r])


def pose_bounds(cov: Array) -> tuple[float, float]:
    """95 % bounds that hold together on ‖t‖ [m] and ‖r‖ [deg] of a zero-mean error of covariance (6, 6)."""
    translation, rotation, _ = norm_percentile(np.zeros((1, 6)), cov[None])
    return float(translation[0]), float(rotation[0])


def residual_filter(half_window: int) -> Array:
    """(2H + 1,) the weights δ_j − c_j of a frame's residual from the quadratic fitted to its 2H + 1 neighbours
    (Savitzky–Golay: the fit's value at the centre is ê_k = Σ_j c_j e_{k+j}, H = ``half_window``)."""
    offsets = np.arange(-half_window, half_window + 1, dtype=float)
    X = np.stack([np.ones(len(offsets)), offsets, offsets**2], axis=1)
    weights = -(X @ np.linalg.solve(X.T @ X, X.T))[half_window]
    weights[half_window] += 1.0
    return weights


class SequenceNoise:
    """Each error component's per-frame noise variance, measured on a sequence of frames as they come.

    The residual r_k = e_k − ê_k of each frame from the quadratic fitted to its 2H + 1 neighbours
    (:func:`residual_filter`) takes out a smooth motion and keeps what varies over fewer frames. For noise of
    variance σ², var r = σ² Σ_j (δ_j − c_j)²; σ² is read from the residuals' robust spread (MAD). Only windows
    of consecutive finite frames count. A vision's error need not be white: a rendered edge's or spot's
    quantisation drifts over tens of frames as the view moves, and only a fit over a longer window than that
    drift separates it from the motion; so the noise is measured at each time scale of :data:`HALF_WINDOWS`
    and the largest taken. Each frame added completes at most one window per scale: the cost of a frame does
    not grow with the sequence.
    """

    def __init__(self, components: int) -> None:
        self.components = components
        self.filters = {h: residual_filter(h) for h in HALF_WINDOWS}
        self.recent: deque[Array] = deque(maxlen=2 * max(HALF_WINDOWS) + 1)
        self.run = 0  #: consecutive finite frames ending with the last one added
        self.residuals: dict[int, list[Array]] = {h: [] for h in HALF_WINDOWS}

    def add(self, error: Array, consecutive: bool) -> None:
        """One frame's error vector (m,); ``consecutive``: it follows the last frame added with no gap."""
        error = np.asarray(error, dtype=float)
        finite = bool(np.isfinite(error).all())
        self.run = 0 if not finite else (self.run + 1 if consecutive else 1)
        self.recent.append(error)
        window = np.array(self.recent)
        for h, weights in self.filters.items():
            if self.run >= len(weights):
                self.residuals[h].append(weights @ window[-len(weights):])

    def variance(self) -> tuple[Array, int]:
        """(m,) the variances, the largest over the scales that have :data:`MIN_DIFFERENCES` windows, and the
        most windows a scale was measured on; NaN variances before the shortest scale has enough."""
        best, count = np.full(self.components, math.nan), 0
        for h, weights in self.filters.items():
            residuals = np.array(self.residuals[h]).reshape(-1, self.components)
            if len(residuals) < MIN_DIFFERENCES:
                continue
            mad = np.median(np.abs(residuals - np.median(residuals, axis=0)), axis=0)
            variance = (MAD_TO_SIGMA * mad) ** 2 / float(weights @ weights)
            best = variance if count == 0 else np.maximum(best, variance)
            count = max(count, len(residuals))
        return best, count


def sequence_noise(errors: Array, consecutive: Array) -> tuple[Array, int]:
    """:class:`SequenceNoise` of a whole sequence of error vectors (N, m) (``consecutive`` (N,): frame k follows
    k − 1 with no gap or loss): the variances (m,) and the number of windows."""
    e = np.asarray(errors, dtype=float)
    meter = SequenceNoise(e.shape[-1])
    for error, follows in zip(e, np.asarray(consecutive, dtype=bool), strict=True):
        meter.add(error, bool(follows))
    return meter.variance()


#: The median of a χ² variable with one degree of freedom: a fit's χ² of pure noise is this in the median.
CHI2_1_MEDIAN = 0.4549


def inconsistency_scale(chi2: Array | list[float], dof: int) -> float:
    """How much more the frames disagree with the model than their noise explains: the median of the recent
    fits' χ² over the median χ² of pure noise (for ``dof`` = 1), at least 1 — the covariance's factor for
    what the noise alone does not show (a part model's mismatch, a view the lines read less well)."""
    values = np.asarray(chi2, dtype=float)
    values = values[np.isfinite(values)]
    if not len(values) or dof < 1:
        return 1.0
    return max(1.0, float(np.median(values)) / (CHI2_1_MEDIAN * dof))
