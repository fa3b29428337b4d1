"""The features' exponential filter ([control] feature_filter): its response, its noise, what it passes
through, and what it does for the paper's law under pixel noise."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vs_lines.config.scenario import load_scenario, scenario_from_dict
from vs_lines.control.measurement import Measurement, unmeasured
from vs_lines.errors import ScenarioError
from vs_lines.geometry import make_pose, so3_exp
from vs_lines.geometry.features import LineFeatures
from vs_lines.loop.smoothing import FeatureSmoother, noise_factor, smoothing_factor
from vs_lines.plants.kinematic_run import simulate
from vs_lines.studies.sweep import SweepSpec, initial_offset


def measurement(batch: int, laser: np.ndarray, h: np.ndarray | None = None, T: np.ndarray | None = None
                ) -> Measurement:
    h = np.broadcast_to(np.eye(3), (batch, 3, 3)).copy() if h is None else h
    f = LineFeatures(h, h.copy(), np.tile([0.0, 0.0, 1.0], (batch, 1)), np.asarray(laser, dtype=float))
    extra = unmeasured(batch, 3)
    if T is not None:
        extra["T_camera_part"] = T
    return Measurement(f, np.zeros((batch, 2)), **extra)


def test_the_factor_is_a_first_order_filter_of_the_time_constant():
    """α = 1 − e^(−dt/τ_f): a step reaches 1 − (1 − α)^n after n cycles, 63 % after τ_f / dt."""
    alpha = smoothing_factor(0.4, 0.02)
    assert alpha == pytest.approx(1 - np.exp(-0.05)) and smoothing_factor(0.0, 0.02) == 0.0
    smoother = FeatureSmoother(alpha)
    outputs = [smoother(measurement(1, [0.0 if n == 0 else 1.0]), np.array([True])).features.laser[0]
               for n in range(21)]
    np.testing.assert_allclose(outputs[1:], 1 - (1 - alpha) ** np.arange(1, 21))
    assert outputs[20] == pytest.approx(1 - np.exp(-1), rel=1e-9)


def test_white_noise_comes_out_scaled_by_the_noise_factor(rng):
    """20 000 frames of N(0, 1) noise: the output's standard deviation is √(α/(2−α)) (within 3 %)."""
    alpha = smoothing_factor(0.3, 0.02)
    smoother = FeatureSmoother(alpha)
    out = [smoother(measurement(1, rng.normal(size=1)), np.array([True])).features.laser[0] for _ in range(20_000)]
    assert np.std(out[200:]) == pytest.approx(noise_factor(alpha), rel=0.03)
    assert noise_factor(0.0) == 1.0


def test_directions_stay_unit_poses_stay_rigid_and_gaps_restart_the_average():
    """Averaged unit vectors are renormalised and averaged rotations projected onto SO(3); a NaN passes and the
    next value starts afresh; an incomplete run restarts from its next measurement."""
    smoother = FeatureSmoother(0.5)
    h0 = np.broadcast_to(np.eye(3), (2, 3, 3)).copy()
    h1 = h0.copy()
    h1[:, 0] = [0.0, 1.0, 0.0]  # a 90° turn of the first line's normal
    T0 = np.stack([np.eye(4)] * 2)
    T1 = np.stack([make_pose(so3_exp([0.0, 0.0, 1.0]), [0.1, 0.0, 0.0])] * 2)
    smoother(measurement(2, [0.0, 0.0], h0, T0), np.array([True, True]))
    out = smoother(measurement(2, [1.0, np.nan], h1, T1), np.array([True, True]))
    np.testing.assert_allclose(np.linalg.norm(out.features.h, axis=-1), 1.0)
    np.testing.assert_allclose(out.features.h[0, 0], np.array([1.0, 1.0, 0.0]) / np.sqrt(2))
    R = out.T_camera_part[0, :3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    assert out.features.laser[0] == 0.5 and np.isnan(out.features.laser[1])
    again = smoother(measurement(2, [2.0, 3.0]), np.array([False, True]))
    assert again.features.laser[0] == 2.0 and again.features.laser[1] == 3.0  # restarted: run 0 incomplete,
    # run 1 after its NaN


def test_a_bad_time_constant_names_the_key():
    with pytest.raises(ScenarioError, match=r"\[control\] feature_filter = -1"):
        scenario_from_dict({"desired": {"distance": 0.5, "view_direction": [-1, -1, -1], "up": [0, 0, 1]},
                            "initial": {"translation": [0.1, 0, 0], "rotation_vector": [0, 0, 0]},
                            "control": {"feature_filter": -1}})
    with pytest.raises(ScenarioError, match="feature_filter"):
        smoothing_factor(float("nan"), 0.02)


def test_under_one_pixel_of_noise_the_paper_law_ends_within_two_millimetres_filtered_or_not():
    """noise-1px, 30 seeded nominal starts, τ = 1 s: with the stop rule's stated accuracy (teaching averages
    the still frames the noise calls for; the loop ends with the window's terminal correction) the paper's law
    ends at a median within 2 mm, with or without a 0.4 s feature filter (whose floor the stop rule knows), and
    every run within 5 mm unfiltered (6 mm filtered: these 30 runs share one teaching, whose reference error
    they all carry); every run converges. (Before the stated accuracy: 7.5 mm median unfiltered.)"""
    scenario = load_scenario("complex")
    scenario = dataclasses.replace(scenario, values={**scenario.values,
                                                     "control": {**scenario.values["control"], "time_constant": 1.0}})
    spec = SweepSpec(scenario, ("plucker",), 30, 0, 0.3, 60.0, condition="noise-1px")
    desired = scenario.desired_pose()
    for feature_filter in (0.0, 0.4):
        setup = dataclasses.replace(spec.setup("plucker"), feature_filter=feature_filter)
        starts = np.stack([desired @ initial_offset(spec, setup, desired, run)[0] for run in range(30)])
        result = simulate(setup, desired, starts, keep_history=False)
        assert np.all(result.status == "converged"), result.message
        assert np.median(result.translation_error_m) <= 2e-3, feature_filter
        assert result.translation_error_m.max() <= (5e-3 if feature_filter == 0 else 6e-3), feature_filter
