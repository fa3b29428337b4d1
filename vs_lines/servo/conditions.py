"""Named robustness conditions for sweeps (``vs-lines sweep --condition NAME``): what is perturbed, and the
convergence thresholds that suit it (noisy features cannot reach the ideal simulator's 1e-9)."""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

from vs_lines.control.activation import ScheduleConfig
from vs_lines.errors import ScenarioError
from vs_lines.kinematic.perturb import Perturbation
from vs_lines.kinematic.simulator import KinematicSetup, Tolerances


class Condition(NamedTuple):
    """A perturbation, the tolerances a run must meet under it, and the schedule thresholds (T_Ω, partial pose)."""

    perturbation: Perturbation
    tolerances: Tolerances | None = None  #: None: the scenario's
    thresholds: float | None = None  #: translation and depth activation thresholds; None: the scenario's


_NOISY = Tolerances(orientation=0.03, image=0.03, laser_px=2.0, settle_steps=50)
CONDITIONS: dict[str, Condition] = {
    "nominal": Condition(Perturbation()),
    "noise-0.5px": Condition(Perturbation(pixel_noise_px=0.5), _NOISY, 0.05),
    "noise-1px": Condition(Perturbation(pixel_noise_px=1.0), Tolerances(0.06, 0.06, 4.0, settle_steps=50), 0.1),
    "focal+5%": Condition(Perturbation(focal_error=0.05)),
    "principal-point-10px": Condition(Perturbation(principal_point_error_px=(10.0, -10.0))),
    "hand-eye-5deg-2cm": Condition(Perturbation(hand_eye_rotation_deg=5.0, hand_eye_translation_m=0.02)),
    "laser-line-5deg": Condition(Perturbation(laser_line_error_deg=5.0)),
    "drop-30%": Condition(Perturbation(drop_rate=0.3)),
    "latency-1": Condition(Perturbation(latency_steps=1)),
}


def apply_condition(setup: KinematicSetup, name: str, seed: int) -> KinematicSetup:
    """``setup`` under condition ``name`` (ScenarioError listing the names if unknown)."""
    if name not in CONDITIONS:
        raise ScenarioError(f"--condition {name!r}: choose one of {', '.join(CONDITIONS)}")
    condition = CONDITIONS[name]
    setup = dataclasses.replace(setup, perturbation=condition.perturbation, seed=seed,
                                tolerances=condition.tolerances or setup.tolerances)
    if condition.thresholds is not None:
        schedule = setup.schedule
        setup = dataclasses.replace(setup, schedule=ScheduleConfig(schedule.mode, condition.thresholds,
                                                                   condition.thresholds, schedule.ramp_time))
    return setup
