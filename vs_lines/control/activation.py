"""Activation schedules of the cascade: when the translation (V_h) and depth (V_l) controls act (§3.2, §4.5).

- ``sequential``: eq (40), V_h is switched on by a Heaviside step once the orientation has converged
  (orientation error Σ‖u̲_i − u̲_i*‖ below ``translation_threshold``; that instant is T_Ω).
- ``simultaneous``: V_h acts from t = 0 (Figures 11-13).
- ``smooth``: like sequential, but V_h ramps in over ``ramp_time`` seconds with a C¹ smoothstep (§3.2, further
  remark 1: "a transition function smoother than the step one").

In every schedule the rotation control is always on, and the depth control is activated once the desired
partial pose is reached (orientation + image error below ``depth_threshold``), as in §4.5 ("depth control is
always activated after the desired partial pose is obtained"); with the same step or ramp shape.

The schedule is a pure state update: :func:`update_schedule` latches the switch-on times, per run.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple

import numpy as np

from vs_lines.errors import ScenarioError
from vs_lines.geometry.vectors import Array
from vs_lines.validation import Spec, check_fields


class Activation(StrEnum):
    """The activation schedules (§3.2, §4.5)."""

    SEQUENTIAL = "sequential"
    SIMULTANEOUS = "simultaneous"
    SMOOTH = "smooth"


#: Ranges of :class:`ScheduleConfig`'s fields.
SCHEDULE_FIELDS = {
    "mode": Spec("choice", choices=tuple(a.value for a in Activation)),
    "translation_threshold": Spec("float", low=0.0, open_low=True),
    "depth_threshold": Spec("float", low=0.0, open_low=True),
    "ramp_time": Spec("float", low=0.0, open_low=True, unit="s"),
}


@dataclass(frozen=True)
class ScheduleConfig:
    """Thresholds of a schedule: orientation error [sum of unit-vector norms], partial-pose error, ramp [s]."""

    mode: Activation = Activation.SIMULTANEOUS  #: a string naming one is converted on construction
    translation_threshold: float = 1e-3
    depth_threshold: float = 1e-3
    ramp_time: float = 1.0

    def __post_init__(self) -> None:
        check_fields(self, SCHEDULE_FIELDS, ScenarioError)
        object.__setattr__(self, "mode", Activation(self.mode))


class ScheduleState(NamedTuple):
    """Switch-on times [s] of the translation and depth controls per run (NaN: not yet)."""

    translation_on: Array
    depth_on: Array


def initial_schedule(config: ScheduleConfig, batch_shape: tuple[int, ...] = ()) -> ScheduleState:
    """The state at t = 0: translation already on for ``simultaneous``, nothing else."""
    on_at_start = 0.0 if config.mode is Activation.SIMULTANEOUS else np.nan
    return ScheduleState(np.full(batch_shape, on_at_start), np.full(batch_shape, np.nan))


def update_schedule(
    state: ScheduleState, config: ScheduleConfig, t: float, orientation_error: Array, image_error: Array
) -> ScheduleState:
    """Latch the switch-on times that the errors measured at time ``t`` [s] trigger."""
    translation_on = np.where(
        np.isnan(state.translation_on) & (orientation_error < config.translation_threshold), t, state.translation_on
    )
    partial_pose = (orientation_error + image_error) < config.depth_threshold
    depth_on = np.where(np.isnan(state.depth_on) & partial_pose, t, state.depth_on)
    return ScheduleState(translation_on, depth_on)


def smoothstep(x: Array) -> Array:
    """3x² − 2x³ on [0, 1], 0 below and 1 above: C¹, monotone."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def activation_weights(state: ScheduleState, config: ScheduleConfig, t: float) -> tuple[Array, Array]:
    """The weights (w_h, w_l) in [0, 1] of V_h and V_l at time ``t`` [s]; 0 until switched on."""
    with np.errstate(invalid="ignore"):
        if config.mode is Activation.SMOOTH:
            weights = [np.nan_to_num(smoothstep((t - on) / config.ramp_time)) for on in state]
        else:
            weights = [(t >= on).astype(float) for on in state]
    return weights[0], weights[1]
