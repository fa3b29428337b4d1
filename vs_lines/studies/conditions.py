"""Named robustness conditions for sweeps (``vs-lines sweep --condition NAME``): what is perturbed.

The stop rule needs no retuning per condition: teaching measures the noise floor through the perturbed
measurement, and the tolerances and latches follow from it (:mod:`vs_lines.loop.floor`)."""

from __future__ import annotations

import dataclasses

from vs_lines.errors import ScenarioError
from vs_lines.kinematic.perturb import Perturbation
from vs_lines.plants.kinematic_run import KinematicSetup

CONDITIONS: dict[str, Perturbation] = {
    "nominal": Perturbation(),
    "noise-0.3px": Perturbation(pixel_noise_px=0.3),
    "noise-0.5px": Perturbation(pixel_noise_px=0.5),
    "noise-1px": Perturbation(pixel_noise_px=1.0),
    "focal+5%": Perturbation(focal_error=0.05),
    "principal-point-10px": Perturbation(principal_point_error_px=(10.0, -10.0)),
    "hand-eye-5deg-2cm": Perturbation(hand_eye_rotation_deg=5.0, hand_eye_translation_m=0.02),
    "laser-line-5deg": Perturbation(laser_line_error_deg=5.0),
    "drop-30%": Perturbation(drop_rate=0.3),
    "latency-1": Perturbation(latency_steps=1),
}


def apply_condition(setup: KinematicSetup, name: str, seed: int) -> KinematicSetup:
    """``setup`` under condition ``name`` (ScenarioError listing the names if unknown)."""
    if name not in CONDITIONS:
        raise ScenarioError(f"--condition {name!r}: choose one of {', '.join(CONDITIONS)}")
    return dataclasses.replace(setup, perturbation=CONDITIONS[name], seed=seed)
