"""Your own control law, run in the ideal-camera simulator next to the paper's.

A law is a plain function ``(current, desired, context) -> camera screw (B, 6)`` on numpy arrays (B runs at
once). This one is the paper's rotation (eq 43) and depth-free translation (eq 49) written out by hand, without
the laser: it controls the lines (orientation and image errors) and leaves the depth along the junction's line
of sight free, which its ``law_spec`` says, so the loop stops it when those errors have settled.

    python examples/your_own_law.py [--scenario translation] [--max-steps 3000]
"""

from __future__ import annotations

import argparse

import numpy as np

from vs_lines.config.scenario import load_scenario
from vs_lines.control.laws import LawContext, law_spec
from vs_lines.control.measurement import Measurement
from vs_lines.geometry.screw import camera_screw
from vs_lines.loop.setups import kinematic_setup
from vs_lines.plants.kinematic_run import simulate


def lines_only(current: Measurement, desired: Measurement, context: LawContext) -> np.ndarray:
    """Ω = μ_u Σ u_i × u_i* (43); V = −μ_h Σ ((u_i × h_i)ᵀ h_i*) h_i (49), weighted by the activation schedule;
    returned as the camera screw (v, ω) = −(V, Ω)."""
    u, h = current.features.u, current.features.h  # (B, n, 3), camera frame
    u_star, h_star = desired.features.u, desired.features.h  # (1, n, 3), taught
    Omega = context.gains.mu_u * np.cross(u, u_star).sum(axis=1)  # (B, 3) [rad/s]
    alignment = np.einsum("bni,bni->bn", np.cross(u, h), np.broadcast_to(h_star, h.shape))  # ε_i (B, n)
    V = -context.gains.mu_h * (alignment[..., None] * h).sum(axis=1)  # (B, 3) [m/s]
    w_h = np.reshape(context.weights[0], (-1, 1))  # translation weight of the schedule, scalar or (B, 1)
    return camera_screw(w_h * V, Omega)


LINES_ONLY = law_spec(lines_only, controls=("orientation", "image"),
                      free="translation along the junction's view line (no laser)",
                      description="eqs (43) and (49) by hand, no laser")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="translation", help="built-in name or TOML path")
    parser.add_argument("--max-steps", type=int, default=None, help="step budget (default: the scenario's)")
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    print(f"{'law':<12} {'status':<10} {'steps':>6} {'Σ‖u−u*‖':>9} {'Σ‖h−h*‖':>9} {'position error [m]':>18}")
    for law in ("plucker", LINES_ONLY):
        setup = kinematic_setup(scenario, controller=law, max_steps=args.max_steps)
        result = simulate(setup, scenario.desired_pose(), scenario.initial_pose())
        name = law if isinstance(law, str) else law.name
        print(f"{name:<12} {result.status[0]:<10} {result.steps[0]:>6} {result.errors.orientation[0]:>9.1e} "
              f"{result.errors.image[0]:>9.1e} {result.translation_error_m[0]:>18.2e}")


if __name__ == "__main__":
    main()
