"""Inverse kinematics: joint positions that put the camera at a requested pose T_world_camera.

Gauss-Newton on the body error e = log(T(q)⁻¹ T*) (6,) [m, rad] with the camera Jacobian (for a redundant
arm, plus a null-space pull toward the start), damped near singularities, clipped to the joint limits,
restarted from seeded random configurations when it stalls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vs_lines.geometry import check_rotation
from vs_lines.geometry.vectors import Array
from vs_lines.robot.dls import null_space_velocity
from vs_lines.robot.errors import UnreachableError
from vs_lines.robot.model import RobotModel, camera_jacobian, camera_pose, pose_log


@dataclass(frozen=True)
class IkConfig:
    """Tolerances and effort of :func:`solve_ik`.

    Attributes:
        tolerance: ‖e‖∞ at convergence [m, rad].
        max_iterations: Gauss-Newton iterations per start.
        restarts: random starts tried after ``q_start`` fails.
        damping: Levenberg-Marquardt damping λ of each step.
        seed: seed of the random starts.
    """

    tolerance: float = 1e-10
    max_iterations: int = 200
    restarts: int = 30
    damping: float = 1e-6
    seed: int = 0


def _descend(robot: RobotModel, T_target: Array, q: Array, config: IkConfig, rest: Array) -> tuple[Array, Array]:
    """Gauss-Newton from q; returns the final q and its error e (6,). A redundant arm's steps also move it, in
    the null space of J, toward ``rest`` (the caller's start): of its many solutions it finds one near it."""
    error = pose_log(camera_pose(robot, q), T_target)
    for _ in range(config.max_iterations):
        if np.max(np.abs(error)) < config.tolerance:
            break
        J = camera_jacobian(robot, q)  # (6, n)
        step = J.T @ np.linalg.solve(J @ J.T + config.damping * np.eye(6), error)
        if robot.nq > 6:
            step += null_space_velocity(J, q, rest, 1.0)  # [rad per iteration]
        step *= min(1.0, 0.5 / max(float(np.max(np.abs(step))), 1e-300))  # at most 0.5 rad per joint
        q = np.clip(q + step, robot.lower, robot.upper)
        error = pose_log(camera_pose(robot, q), T_target)
    return q, error


def solve_ik(robot: RobotModel, T_world_camera: Array, q_start: object,
             config: IkConfig = IkConfig()) -> Array:
    """Joint positions q (n,) [rad] with camera_pose(q) = T_world_camera to ``config.tolerance``.

    Starts from ``q_start``, then from seeded random configurations; of the converged ones, returns the
    closest to ``q_start``. Raises :class:`UnreachableError` with the best residual when none converges.
    """
    T_target = np.asarray(T_world_camera, dtype=float)
    check_rotation(T_target[:3, :3], "T_world_camera rotation")
    q0 = np.clip(np.asarray(q_start, dtype=float), robot.lower, robot.upper)
    rng = np.random.default_rng(config.seed)
    starts = [q0] + [rng.uniform(np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi))
                     for _ in range(config.restarts)]
    solutions, best = [], (np.inf, np.inf)
    for start in starts:
        q, error = _descend(robot, T_target, start, config, q0)
        if np.max(np.abs(error)) < config.tolerance:
            solutions.append(q)
            if len(solutions) >= 4 or start is q0:
                break
        best = min(best, (float(np.linalg.norm(error[:3])), float(np.linalg.norm(error[3:]))))
    if not solutions:
        raise _unreachable(robot, T_target, best)
    return min(solutions, key=lambda s: float(np.linalg.norm(s - q0)))


def _unreachable(robot: RobotModel, T_target: Array, best: tuple[float, float]) -> UnreachableError:
    T_base_camera = np.linalg.inv(robot.rig.T_world_base) @ T_target
    shoulder = np.array([0.0, 0.0, robot.rig.shoulder_height_m])  # [m] the shoulder in the root link
    distance = float(np.linalg.norm(T_base_camera[:3, 3] - shoulder))
    return UnreachableError(
        f"the camera pose at {np.round(T_target[:3, 3], 4).tolist()} m (world) is out of reach: "
        f"it is {distance:.3f} m from the {robot.rig.name} shoulder, which reaches at most about "
        f"{robot.rig.reach_m:.3f} m plus the camera offset; best residual {best[0]:.3g} m, "
        f"{np.degrees(best[1]):.3g} deg. "
        "Move the part closer to the arm or the camera closer to the part.")
