"""Robustness conditions of the kinematic simulator: each perturbs what it says, and the paper's law under it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vs_lines.config.scenario import load_scenario
from vs_lines.errors import ScenarioError
from vs_lines.geometry import inverse, se3_exp
from vs_lines.kinematic import observe
from vs_lines.kinematic.perturb import Measurer, Perturbation, adjoint
from vs_lines.loop.setups import kinematic_setup
from vs_lines.plants.kinematic_run import simulate
from vs_lines.studies.conditions import apply_condition


@pytest.fixture(scope="module")
def complex_case():
    scenario = load_scenario("complex")
    return scenario, kinematic_setup(scenario), scenario.desired_pose(), scenario.initial_pose()


def run(setup, desired, initial, condition: str, seed: int = 0):
    return simulate(apply_condition(setup, condition, seed), desired, initial, keep_history=False)


@pytest.mark.parametrize("condition", ["focal+5%", "principal-point-10px", "hand-eye-5deg-2cm", "laser-line-5deg",
                                       "drop-30%", "latency-1"])
def test_taught_pose_is_still_reached_exactly(complex_case, condition):
    """Calibration, hand-eye, laser-line, drop and latency errors: taught by the same camera, the law still
    brings it back to the taught pose (to 1e-6 m and 1e-6 rad)."""
    _, setup, desired, initial = complex_case
    result = run(setup, desired, initial, condition)
    assert result.status[0] == "converged"
    assert result.translation_error_m[0] < 1e-6 and result.rotation_error_rad[0] < 1e-6


def test_pixel_noise_bounds_the_accuracy(complex_case):
    """σ = 0.5 px: the run converges to its noise floor; orientation within 0.5°, depth within a few cm
    (σ / k with k ≈ 85 px/m)."""
    _, setup, desired, initial = complex_case
    result = run(setup, desired, initial, "noise-0.5px")
    assert result.status[0] == "converged"
    assert np.degrees(result.rotation_error_rad[0]) < 0.5 and result.translation_error_m[0] < 0.08


def test_noise_is_seeded_and_measured_from_pixels(complex_case):
    """The same seed gives the same noisy features; the noise on h̲ scales with σ."""
    _, setup, desired, _ = complex_case
    obs = observe(desired, setup.lines, setup.camera, setup.laser, None)
    errors = []
    for sigma in (0.5, 2.0):
        draws = [Measurer(Perturbation(pixel_noise_px=sigma), setup.camera.K, None, 1, 7)(obs).features.h
                 for _ in range(2)]
        assert np.array_equal(draws[0], draws[1])
        errors.append(np.abs(draws[0] - obs.features.h).max())
    assert 2.0 < errors[1] / errors[0] < 8.0


def test_latency_and_drops_replay_old_measurements(complex_case):
    """latency-1 hands the controller the previous cycle's observation; a dropped frame repeats the last."""
    _, setup, desired, initial = complex_case
    first, second = (observe(T[None], setup.lines, setup.camera, setup.laser, None) for T in (desired, initial))
    late = Measurer(Perturbation(latency_steps=1), setup.camera.K, None, 1, 0)
    assert late(first) is first and late(second) is first
    dropping = Measurer(Perturbation(drop_rate=0.999999), setup.camera.K, None, 1, 0)
    dropping(first)
    assert np.array_equal(dropping(second).features.h, first.features.h)


def test_adjoint_moves_screws_between_frames(rng):
    """Ad_T ξ is the same motion seen from the other frame: T exp(ξ ε) T⁻¹ = exp((Ad_T ξ) ε) (to second order)."""
    T = se3_exp(rng.normal(size=6))
    xi = rng.normal(size=6)
    eps = 1e-6
    moved = T @ se3_exp(xi * eps) @ inverse(T)
    assert np.allclose(moved, se3_exp(adjoint(T) @ xi * eps), atol=1e-11)


def test_unknown_condition_is_refused(complex_case):
    """An unknown condition name lists the valid ones."""
    _, setup, _, _ = complex_case
    with pytest.raises(ScenarioError, match="noise-0.5px"):
        apply_condition(setup, "gremlins", 0)
    with pytest.raises(ScenarioError, match=r"^drop_rate = 1.5: must be a finite number ≥ 0 and < 1$"):
        dataclasses.replace(Perturbation(), drop_rate=1.5)
