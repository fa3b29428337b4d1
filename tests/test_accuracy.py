"""The stated accuracy (vs_lines/loop/accuracy.py): the bound covers the true error, it is tight enough to
mean something, the pose sensitivity is the features' true derivative, and a required accuracy is honoured."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vs_lines.config.scenario import load_scenario
from vs_lines.geometry.se3 import se3_exp
from vs_lines.kinematic.observe import observe
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.kinematic.teach import teach
from vs_lines.loop.accuracy import (
    CONFIDENCE,
    PROBE_AMPLITUDES,
    PROBE_DOUBLINGS,
    PROBE_FRAMES,
    Requirement,
    accuracy_model,
    error_vector,
    further_probes,
    norm_percentile,
    pose_sensitivity,
    probe_displacements,
    probe_groups,
    probe_readings,
    tangent_basis,
    unresolved_covariance,
)
from vs_lines.loop.setups import kinematic_setup
from vs_lines.model.part import orthogonal_trihedron
from vs_lines.plants.kinematic_run import simulate
from vs_lines.studies.coverage import Condition, coverage_table, run_condition


def test_the_small_kinematic_study_covers_the_true_error():
    """120 runs under pixel noise (0.3 and 1 px, 12 teachings of 5 runs each): the true translation and
    rotation errors are both within their stated bounds in ≥ 90 % of the converged runs, and the bound is no
    more than five times the typical error (median true/bound ≥ 0.2)."""
    records = []
    for condition in ("noise-0.3px", "noise-1px"):
        records += run_condition(Condition(condition, condition=condition), 60, seed=100, per_teaching=5)
    _, pooled = coverage_table(records, {"noise-0.3px", "noise-1px"})
    assert pooled["converged"] >= 110
    assert pooled["covered"] >= 0.90, pooled
    assert pooled["median_true_over_bound_translation"] >= 0.2, pooled
    assert pooled["median_true_over_bound_rotation"] >= 0.2, pooled


def test_the_pose_sensitivity_is_the_features_derivative():
    """J from the central differences predicts the error vector of a small displacement to second order."""
    lines, camera, laser = orthogonal_trihedron(), IdealCamera(unbounded=True), LaserPointer()
    scenario = load_scenario("complex")
    T = scenario.desired_pose()
    taught = teach(T, lines, camera, laser)

    def features_at(poses):
        return observe(poses, lines, camera, laser, taught.laser_line).features

    reference = features_at(T[None])
    one = type(reference)(reference.h[0], reference.u[0], reference.junction[0], reference.laser[0])
    basis = tangent_basis(one.h)
    J = pose_sensitivity(features_at, T, one, basis, laser=True)
    assert J.shape == (7, 6) and np.linalg.matrix_rank(J) == 6
    for scale in (1e-4, 1e-3):
        dx = scale * np.array([0.3, -0.2, 0.5, 0.01, -0.02, 0.015])
        e = error_vector(features_at((T @ se3_exp(dx))[None]), one, basis, laser=True)[0]
        assert np.linalg.norm(e - J @ dx) <= 50 * scale**2 * np.linalg.norm(J @ dx) / scale


def test_the_norm_percentile_is_that_of_the_gaussian():
    """The bounds of an isotropic N(0, σ² I) translation hold together at 95 %: each at 97.5 %, the χ₃
    quantile, within the draws' precision."""
    sigma = 1e-3
    cov = np.diag([sigma**2] * 3 + [1e-8] * 3)[None]
    translation, rotation, _ = norm_percentile(np.zeros((1, 6)), cov)
    chi3_975 = math.sqrt(9.348)  # χ²₃ 97.5 % quantile
    assert translation[0] == pytest.approx(chi3_975 * sigma, rel=0.05)
    assert rotation[0] == pytest.approx(math.degrees(chi3_975 * 1e-4), rel=0.05)
    assert CONFIDENCE == 0.95


def test_a_required_accuracy_below_the_floor_ends_accuracy_not_reached_naming_what_limits_it():
    """noise-1px: 0.01 mm is below what 1 px of noise lets the taught reference resolve: the run ends
    accuracy_not_reached as soon as it has settled, saying which DoF and feature limit it; 10 mm is met
    (converged, the true error within it)."""
    scenario = load_scenario("complex")
    from vs_lines.studies.conditions import apply_condition

    for mm, expected in ((0.01, "accuracy_not_reached"), (10.0, "converged")):
        setup = apply_condition(kinematic_setup(scenario.with_requirement(mm, None)), "noise-1px", 3)
        result = simulate(setup, scenario.desired_pose(), scenario.initial_pose(), keep_history=False)
        assert result.status[0] == expected, result.message[0]
        if expected == "converged":
            assert result.translation_error_m[0] <= 1e-3 * mm
            assert result.accuracy.translation_m[0] <= 1e-3 * mm
        else:
            assert "laser s" in result.message[0] and "mm" in result.message[0]
            assert result.steps[0] < setup.max_steps


def test_a_free_law_states_no_translation_bound():
    """line IBVS leaves the depth along the junction's view line free: its translation bound is None (free
    named), its rotation bound stated; a required translation accuracy can never be met."""
    scenario = load_scenario("complex")
    setup = kinematic_setup(scenario, controller="line-ibvs")
    result = simulate(setup, scenario.desired_pose(), scenario.initial_pose(), keep_history=False)
    block = result.accuracy.as_dict(0)
    assert block["translation_m"] is None and block["rotation_deg"] is not None and block["free"]
    assert not Requirement(1e-3).met(result.accuracy)[0]


def _probe_errors(J, displacements, response, sigma, frames, rng):
    """Probe frames' error vectors (P, F, m): the features of ``response``(d) with white noise ``sigma``."""
    seen = np.stack([J @ response(d) for d in displacements])
    return seen[:, None, :] + sigma * rng.standard_normal((len(displacements), frames, J.shape[0]))


def _dead_zone(unit, width):
    """The features' response to a displacement d: its part along ``unit`` shrunk by ``width`` (a dead zone)."""
    def response(d):
        along = unit @ d
        return d - unit * np.sign(along) * min(abs(along), width)
    return response


def _model(rng, sigma=0.01):
    J = rng.normal(size=(7, 6))
    return J, accuracy_model(J, sigma * rng.standard_normal((200, 7)), np.zeros((0, 7)),
                             tuple(f"c{i}" for i in range(7)))


def test_the_probe_covers_every_direction_of_the_estimate(rng):
    """The probes go along each of the six principal directions of a frame's estimate, the noisiest first, at
    PROBE_AMPLITUDES of its σ there."""
    _, model = _model(rng)
    steps = probe_displacements(model, 1.0)
    groups = probe_groups(steps)
    assert steps.shape == (6 * len(PROBE_AMPLITUDES), 6) and list(np.unique(groups)) == list(range(6))
    assert all((groups[6 * 0 + i] == groups[0]) for i in range(len(PROBE_AMPLITUDES)))
    scale = np.eye(6)  # a junction 1 m away: a turn weighs as the motion it gives there
    sigma = [math.sqrt(steps[g * len(PROBE_AMPLITUDES) + len(PROBE_AMPLITUDES) - 1] @ scale
                       @ np.linalg.pinv(scale @ model.frame_cov @ scale) @ scale
                       @ steps[g * len(PROBE_AMPLITUDES) + len(PROBE_AMPLITUDES) - 1]) for g in range(6)]
    assert np.allclose(sigma, max(PROBE_AMPLITUDES), rtol=1e-6)  # each at 4 σ of its own direction
    noise = [np.linalg.norm(scale @ steps[g * len(PROBE_AMPLITUDES)]) for g in range(6)]
    assert noise == sorted(noise, reverse=True)


@pytest.mark.parametrize(("dead_zone", "direction"), [(0.0, 0), (1.0, 0), (1.0, 4)])
def test_the_probe_finds_motion_the_imaging_does_not_resolve(rng, dead_zone, direction):
    """Features that miss a displacement smaller than ``dead_zone`` (in the largest probe's size) along one of
    the estimate's directions, the noisiest or another, make the unresolved covariance that size there;
    features that follow every displacement leave it zero."""
    J, model = _model(rng)
    steps = probe_displacements(model, 1.0)
    first = steps[direction * len(PROBE_AMPLITUDES):(direction + 1) * len(PROBE_AMPLITUDES)]
    unit = first[-1] / np.linalg.norm(first[-1])
    response = _dead_zone(unit, dead_zone * np.linalg.norm(first[-1]))
    e = _probe_errors(J, steps, response, 0.01, PROBE_FRAMES, rng)
    unresolved = unresolved_covariance(model, steps, e)
    missed = np.array([d - response(d) for d in steps])
    groups = probe_groups(steps)
    if not dead_zone:  # noise alone: nothing kept
        assert float(np.trace(unresolved)) == 0.0
    else:  # along the dead zone: at least what its own direction's probes missed there, at most what
        # every direction's did (a small miss of a direction at an angle to it is below the significance kept)
        along = [float(np.mean((missed[groups == g] @ unit) ** 2)) for g in np.unique(groups)]
        assert 0.5 * along[direction] <= abs(unit @ unresolved @ unit) <= 1.35 * sum(along)


@pytest.mark.parametrize("dead_zone", [0.0, 2.5, 12.0])
def test_probes_reach_past_a_dead_zone_wider_than_they_are(rng, dead_zone):
    """Probing doubles its reach along a direction while its largest probes there read under half their motion:
    a dead zone (in units of that direction's largest first probe) is probed past its edge, so the unresolved
    covariance covers its extent (the first probes alone, all inside it, made it too small); features that
    follow every motion need no more probes."""
    J, model = _model(rng)
    steps = probe_displacements(model, 1.0)
    unit = steps[len(PROBE_AMPLITUDES) - 1] / np.linalg.norm(steps[len(PROBE_AMPLITUDES) - 1])
    width = dead_zone * np.linalg.norm(steps[len(PROBE_AMPLITUDES) - 1])
    response = _dead_zone(unit, width)
    probes = steps
    for doubling in range(PROBE_DOUBLINGS + 1):  # as the cell's teaching probes
        e = _probe_errors(J, probes, response, 0.01, PROBE_FRAMES, rng)
        more = further_probes(probes, probe_readings(model, probes, e))
        if not len(more) or doubling == PROBE_DOUBLINGS:
            break
        probes = np.concatenate([probes, more])
    along = np.abs(probes[probe_groups(probes) == 0] @ unit)  # the probes of the dead zone's direction
    if dead_zone == 0.0:
        assert len(probes) == len(steps)  # every direction read its motion at once
        return
    unresolved = unresolved_covariance(model, probes, e)
    if 2**PROBE_DOUBLINGS * np.linalg.norm(steps[len(PROBE_AMPLITUDES) - 1]) >= 2 * width:  # within reach
        assert along.max() > width and not len(more)
        assert math.sqrt(abs(unit @ unresolved @ unit)) > 0.5 * width  # the dead zone's extent, not the probes'
        first = unresolved_covariance(model, steps, e[: len(steps)])
        assert abs(unit @ unresolved @ unit) > 1.5 * abs(unit @ first @ unit)
    else:  # beyond reach: every doubling spent, that direction's last probes still reading under half
        assert len(more) and along.max() < 2 * width
