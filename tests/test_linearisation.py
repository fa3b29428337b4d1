"""The closed loop linearised at the taught pose (central finite differences of camera pose → features → law →
screw, ``loop/linearisation.py``): plucker-visible has eq (43)'s linearisation — all six rates at 1/τ and no
rotation driven by the translation error — and the whole loop behaves so from small offsets."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vs_lines.config.scenario import Scenario, scenario_from_dict
from vs_lines.control.laws import LawSpec, visible_law
from vs_lines.geometry import inverse, so3_log
from vs_lines.geometry.se3 import make_pose, se3_exp
from vs_lines.loop.linearisation import closed_loop_jacobian, linearise
from vs_lines.loop.setups import kinematic_setup
from vs_lines.plants.kinematic_run import simulate


def taught(time_constant: float = 1.0) -> Scenario:
    """``complex``'s taught pose with every law's nominal time constant τ [s]."""
    return scenario_from_dict({
        "desired": {"distance": 0.6, "view_direction": [-1.0, -1.0, -1.0], "up": [0.0, 0.0, 1.0]},
        "initial": {"translation": [0.0, 0.0, 0.0], "rotation_vector": [0.0, 0.0, 0.0]},
        "control": {"time_constant": time_constant, "activation": "simultaneous"}})


@pytest.mark.parametrize("tau", [1.0, 0.5])
def test_plucker_visible_has_six_rates_at_one_over_tau_and_the_papers_decoupling(tau):
    """−eig(∂ξ/∂δ) within 1/τ ± 10 % on all six modes, ‖∂ω/∂t‖ ≤ 1 % of ‖∂ω/∂θ‖ at the goal."""
    scenario = taught(tau)
    lin = linearise(kinematic_setup(scenario, controller="plucker-visible"), scenario.desired_pose())
    assert np.all(np.isreal(lin.rates))
    np.testing.assert_allclose(np.real(lin.rates), 1.0 / tau, rtol=0.10)
    assert lin.coupling <= 0.01


def test_the_ungated_variant_fails_both_conditions():
    """The check can fail: the constant κ = 8 of the previous law gives rates 0.42 and 5.6 and ∂ω/∂t ≠ 0."""
    scenario = taught()
    setup = kinematic_setup(scenario, controller=LawSpec("ungated", visible_law(8.0, 0.0)))
    lin = linearise(setup, scenario.desired_pose())
    assert np.real(lin.rates).min() < 0.5 and np.real(lin.rates).max() > 5.0
    assert lin.coupling > 1.0


def test_the_jacobian_does_not_depend_on_the_difference_step():
    """A = ∂ξ/∂δ from steps 1e-6 and 1e-5 agree to 1e-7: the centring term is O(‖δ‖³) and the rest smooth, so
    the central difference's error is O(step²)."""
    scenario = taught()
    setup = kinematic_setup(scenario, controller="plucker-visible")
    np.testing.assert_allclose(closed_loop_jacobian(setup, scenario.desired_pose(), 1e-6),
                               closed_loop_jacobian(setup, scenario.desired_pose(), 1e-5), atol=1e-7)


def test_from_small_offsets_the_loop_keeps_one_over_e_after_tau_and_never_rotates_on_a_translation():
    """Each DoF offset by 2 mm or 0.02 rad in turn: after τ = 1 s (50 cycles) that DoF keeps e⁻¹ ± 10 % of it,
    and a pure translation offset is corrected without any rotation."""
    scenario = taught()
    setup = kinematic_setup(scenario, controller="plucker-visible", max_steps=50)
    offsets = np.eye(6) * np.array([2e-3] * 3 + [2e-2] * 3)  # (t, θ) in the taught camera frame [m, rad]
    desired = scenario.desired_pose()
    result = simulate(setup, desired, desired @ se3_exp(offsets))
    relative = inverse(desired) @ result.history.T_part_camera[-1]  # (6, 4, 4)
    remaining = np.concatenate([relative[:, :3, 3], so3_log(relative[:, :3, :3])], -1)  # (6, 6)
    kept = np.diag(remaining) / np.diag(offsets)
    np.testing.assert_allclose(kept, math.exp(-1.0), rtol=0.10)
    rotation_on_translation = np.linalg.norm(so3_log(result.history.T_part_camera[:, :3, :3, :3]
                                                     .swapaxes(-1, -2) @ desired[:3, :3]), axis=-1)
    assert rotation_on_translation.max() < 1e-9


def test_pure_translation_offset_gives_no_rotation_command_far_from_the_goal():
    """The gate reads L_u, which translation does not change: 5 cm off, ω = 0 exactly as for eq (43)."""
    scenario = taught()
    setup = kinematic_setup(scenario, controller="plucker-visible", max_steps=1)
    start = scenario.desired_pose() @ make_pose(np.eye(3), np.array([0.05, -0.03, 0.02]))
    result = simulate(setup, scenario.desired_pose(), start)
    assert np.abs(result.history.screw[0, 0, 3:]).max() < 1e-12
