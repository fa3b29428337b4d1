"""Tests of screw → q̇ by damped least squares: exact when well conditioned, scaled (never exceeded) at
limits."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vs_lines import robot as vr

# A well-conditioned elbow-up configuration looking down at the cell [rad].
Q_GOOD = np.array([0.0, -1.9, 2.08, -2.54, -0.96, -0.52])


@pytest.fixture(scope="module")
def robot() -> vr.RobotModel:
    return vr.load_robot()


def test_well_conditioned_screw_is_realised_exactly(robot: vr.RobotModel) -> None:
    """Away from limits and singularities J q̇ = ξ to 1e-12 with scale 1 and no reasons."""
    xi = np.array([0.03, -0.02, 0.04, 0.1, -0.08, 0.15])
    solution = vr.screw_to_qdot(robot, Q_GOOD, xi)
    np.testing.assert_allclose(solution.realised, xi, atol=1e-12)
    assert solution.scale == 1.0 and solution.damping == 0.0 and solution.reasons == ()


def test_velocity_limit_scales_the_whole_screw(robot: vr.RobotModel) -> None:
    """A screw too fast for the joints is scaled uniformly to the velocity limit, and the joint is named."""
    xi = 20.0 * np.array([0.03, -0.02, 0.04, 0.1, -0.08, 0.15])
    solution = vr.screw_to_qdot(robot, Q_GOOD, xi)
    assert 0.0 < solution.scale < 1.0
    assert np.all(np.abs(solution.qdot) <= robot.velocity_limit + 1e-12)
    assert np.isclose(np.max(np.abs(solution.qdot) / robot.velocity_limit), 1.0)
    np.testing.assert_allclose(solution.realised, solution.scale * xi, atol=1e-12)
    assert any(r.startswith("velocity limit: ") for r in solution.reasons)


def test_position_limit_stops_the_joint_before_its_limit(robot: vr.RobotModel) -> None:
    """Moving the elbow towards its limit is slowed to reach at most the margin within the horizon."""
    config = vr.DlsConfig()
    q = Q_GOOD.copy()
    q[2] = robot.upper[2] - config.position_margin - 0.001
    qdot_wanted = np.zeros(6)
    qdot_wanted[2] = 1.0
    xi = vr.camera_jacobian(robot, q) @ qdot_wanted
    solution = vr.screw_to_qdot(robot, q, xi, config)
    assert solution.qdot[2] * config.horizon <= 0.001 + 1e-12
    assert solution.scale < 0.02
    assert any("position limit: elbow_joint" in r for r in solution.reasons)


def test_wrist_singularity_is_damped_and_reported(robot: vr.RobotModel) -> None:
    """At the wrist singularity (wrist 2 = 0) the screw is damped, reported and no larger than commanded."""
    q = Q_GOOD.copy()
    q[4] = 0.0
    xi = np.array([0.03, -0.02, 0.04, 0.1, -0.08, 0.15])
    solution = vr.screw_to_qdot(robot, q, xi)
    assert solution.sigma_min < 1e-9 and solution.damping > 0.0
    assert any(r.startswith("near singularity") for r in solution.reasons)
    assert np.linalg.norm(solution.realised) < np.linalg.norm(xi)
    assert np.all(np.isfinite(solution.qdot))


@settings(max_examples=200, derandomize=True, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), rank_drop=st.floats(0.0, 1.0))
def test_realised_screw_never_exceeds_the_command(seed: int, rank_drop: float) -> None:
    """For any Jacobian, the realised screw is the command shrunk along each left singular direction."""
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(6, 6))
    U, sigma, Vt = np.linalg.svd(J)
    sigma[-1] *= rank_drop * 0.05  # from exactly singular to mildly ill-conditioned
    J = U @ np.diag(sigma) @ Vt
    xi = rng.normal(size=6)
    limits = np.full(6, 1.0)
    solution = vr.solve_screw(J, xi, np.zeros(6), -10 * limits, 10 * limits, limits)
    along_command, along_realised = U.T @ xi, U.T @ solution.realised
    assert np.all(np.abs(along_realised) <= np.abs(along_command) + 1e-9)
    assert np.all(along_realised * along_command >= -1e-12)
    assert np.all(np.abs(solution.qdot) <= limits + 1e-12)


def test_bad_screw_and_config_are_rejected(robot: vr.RobotModel) -> None:
    """A screw that is not 6 finite numbers, or a non-positive tuning value, raises RobotError."""
    with pytest.raises(vr.RobotError, match="6 finite numbers"):
        vr.screw_to_qdot(robot, Q_GOOD, [0.0, np.nan, 0, 0, 0, 0])
    with pytest.raises(vr.RobotError, match=r"^horizon = -1.0: must be a finite number > 0 \[s\]$"):
        vr.DlsConfig(horizon=-1.0)
