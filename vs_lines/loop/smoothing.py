"""Exponential smoothing of the measured features (``[control] feature_filter``), for every law and plant.

y_t = y_{t−1} + α (m_t − y_{t−1}) with α = 1 − exp(−dt / τ_f): a first-order low-pass of time constant τ_f
[s] on each measured quantity (h̲_i, u̲_i, u̲_l, s, the spot, the points, depths, the pose), at the loop's period
dt. Fed white noise of standard deviation σ, its output has σ √(α / (2 − α)) (the stationary variance of that
first-order recursion), so the stop rule's floor, which teaching measures on single frames, is scaled by
:func:`noise_factor` (the tolerances follow, never below the plant's resolution). Where the frames' errors are
not white (a render's bias that varies between poses) the scaled floor may be too tight, and such a run settles
by the plateau rule instead.

Directions are renormalised after each step (h̲_i, u̲_i, u̲_l unit) and the pose's rotation projected back onto
SO(3). A quantity that is not measured (NaN) passes through and the next measurement of it restarts its
average; so does every quantity of a run whose measurement is incomplete.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vs_lines import settings
from vs_lines.control.measurement import Measurement
from vs_lines.errors import ScenarioError
from vs_lines.geometry.vectors import Array
from vs_lines.validation import Spec

FEATURE_FILTER = settings.FEATURE_FILTER  #: the filter's time constant τ_f [s]; 0: no filter

_UNIT = ("h", "u", "junction")  #: the unit directions of LineFeatures
_FIELDS = ("spot_px", "points_xy", "points_depth", "line_depth", "T_camera_part")


def smoothing_factor(time_constant_s: float, dt: float) -> float:
    """α = 1 − exp(−dt / τ_f) of a filter of time constant ``time_constant_s`` [s] at period ``dt`` [s]; 0
    (no filter) for τ_f = 0."""
    tau = FEATURE_FILTER.check(time_constant_s, "feature_filter", ScenarioError)
    return 0.0 if tau == 0.0 else 1.0 - math.exp(-dt / tau)


def noise_factor(alpha: float) -> float:
    """√(α / (2 − α)): the filter's output noise over its input's, for white noise (1 without a filter)."""
    return 1.0 if alpha == 0.0 else math.sqrt(alpha / (2.0 - alpha))


class FeatureSmoother:
    """The filter's state for B runs; call it with each cycle's measurement to get the smoothed one."""

    def __init__(self, alpha: float) -> None:
        self.alpha = Spec("float", low=0.0, high=1.0, open_low=True).check(alpha, "alpha", ScenarioError)
        self._state: dict[str, Array] = {}

    def __call__(self, m: Measurement, complete: Array) -> Measurement:
        """The smoothed measurement; ``complete`` (B,) False where the run's measurement is not whole."""
        f = m.features
        current = {name: getattr(f, name) for name in (*_UNIT, "laser")} | {name: getattr(m, name) for name in _FIELDS}
        out = {name: self._step(name, np.asarray(value, dtype=float), complete) for name, value in current.items()}
        for name in _UNIT:
            out[name] = out[name] / np.linalg.norm(out[name], axis=-1, keepdims=True)
        out["T_camera_part"] = _on_se3(out["T_camera_part"])
        features = dataclasses.replace(f, **{name: out[name] for name in (*_UNIT, "laser")})
        return m._replace(features=features, **{name: out[name] for name in _FIELDS})

    def _step(self, name: str, value: Array, complete: Array) -> Array:
        previous = self._state.get(name)
        if previous is None or previous.shape != value.shape:
            self._state[name] = value.copy()
            return value
        restart = ~np.isfinite(previous) | ~complete.reshape(complete.shape + (1,) * (value.ndim - 1))
        smoothed = np.where(restart, value, previous + self.alpha * (value - previous))
        self._state[name] = smoothed
        return smoothed


def _on_se3(T: Array) -> Array:
    """Poses (B, 4, 4) with their rotation blocks replaced by the nearest rotations (NaN poses untouched)."""
    finite = np.isfinite(T).all((-2, -1))
    if not finite.any():
        return T
    out = T.copy()
    U, _, Vt = np.linalg.svd(T[finite, :3, :3])
    out[finite, :3, :3] = U @ Vt
    return out
