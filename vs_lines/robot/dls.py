"""Camera screw → joint velocities by damped least squares, within joint position and velocity limits.

Notation (Nakamura & Hanafusa damping, uniform scaling for the limits):

=========  ====================  ===============================================================  ========
maths      code                  meaning                                                          unit
=========  ====================  ===============================================================  ========
J          ``jacobian``          (6, n) camera-frame Jacobian, ξ = J q̇                             m, --
ξ          ``screw``             commanded camera screw (v, ω), camera frame                       m/s, rad/s
σ_i        ``sigma``             singular values of J, J = U Σ Vᵀ
λ          ``damping``           λ² = λ_max² (1 − (σ_min/ε)²) when σ_min < ε, else 0
q̇_dls      --                    V diag(σ/(σ² + λ²)) Uᵀ ξ
N          --                    (n, n − 6) the right singular vectors of J beyond its six: J N = 0
k_p        ``posture_gain``      null-space gain toward the rest posture q_r                        1/s
q̇_n        --                    N Nᵀ k_p (q_r − q): a redundant arm's self-motion, 0 when n = 6    rad/s
s          ``scale``             largest s ≤ 1 with s (q̇_dls + q̇_n) inside the velocity and position limits
q̇          ``qdot``              s (q̇_dls + q̇_n)                                                  rad/s
ξ_r        ``realised``          J q̇ = s U diag(σ²/(σ² + λ²)) Uᵀ ξ: never larger than ξ            m/s, rad/s
=========  ====================  ===============================================================  ========

Every singular direction of ξ is shrunk by a factor in [0, 1] and the whole command by s ∈ [0, 1], so the
realised screw is never larger than the commanded one along any singular direction; ``reasons`` says why. The
posture term of a redundant arm (the Panda's seventh joint) moves the joints without moving the camera (J q̇_n = 0
exactly, to first order in the pose): it keeps the elbow near the rest posture instead of drifting to a limit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vs_lines.geometry.vectors import Array
from vs_lines.robot.errors import RobotError
from vs_lines.robot.model import RobotModel, camera_jacobian
from vs_lines.validation import Spec, check_fields

#: Ranges of :class:`DlsConfig`'s fields: each finite and > 0.
DLS_FIELDS = {
    "singular_threshold": Spec("float", low=0.0, open_low=True),
    "max_damping": Spec("float", low=0.0, open_low=True),
    "position_margin": Spec("float", low=0.0, open_low=True, unit="rad"),
    "horizon": Spec("float", low=0.0, open_low=True, unit="s"),
    "posture_gain": Spec("float", low=0.0, open_low=True, unit="1/s"),
}


@dataclass(frozen=True)
class DlsConfig:
    """Tuning of :func:`solve_screw`.

    Attributes:
        singular_threshold: ε, σ_min below which damping starts [m or rad, mixed units of J].
        max_damping: λ_max, the damping at σ_min = 0.
        position_margin: keep joints this far inside their position limits [rad].
        horizon: a joint may cover at most its distance to the margin in this time [s] (≥ one control period).
        posture_gain: k_p, rate of the null-space pull toward the rest posture [1/s] (redundant arms only).
    """

    singular_threshold: float = 0.04
    max_damping: float = 0.04
    position_margin: float = 0.02
    horizon: float = 0.1
    posture_gain: float = 1.0

    def __post_init__(self) -> None:
        check_fields(self, DLS_FIELDS, RobotError)


class ScrewSolution(NamedTuple):
    """Result of :func:`solve_screw`.

    Attributes:
        qdot: (n,) joint velocities to apply [rad/s].
        realised: (6,) the camera screw J q̇ they produce [m/s, rad/s].
        scale: s ∈ [0, 1], the uniform scaling applied for the limits.
        sigma_min: smallest singular value of J (0 at a singularity).
        damping: λ used.
        reasons: human-readable reasons why ξ was not realised in full; empty when it was.
    """

    qdot: Array
    realised: Array
    scale: float
    sigma_min: float
    damping: float
    reasons: tuple[str, ...]


def damped_pseudo_inverse_solve(jacobian: Array, screw: Array,
                                config: DlsConfig) -> tuple[Array, float, float]:
    """q̇_dls, σ_min and λ (see the module table)."""
    U, sigma, Vt = np.linalg.svd(jacobian, full_matrices=False)
    sigma_min = float(sigma[-1])
    ratio = min(sigma_min / config.singular_threshold, 1.0)
    damping = config.max_damping * float(np.sqrt(1.0 - ratio**2))
    qdot = Vt.T @ ((sigma / (sigma**2 + damping**2)) * (U.T @ screw))
    return qdot, sigma_min, damping


def null_space_velocity(jacobian: Array, q: Array, rest: Array, gain: float) -> Array:
    """q̇_n = N Nᵀ k_p (q_r − q) (n,) [rad/s]: the pull toward the rest posture projected on the null space of J
    (the right singular vectors beyond the sixth), zero for a non-redundant arm."""
    _, _, Vt = np.linalg.svd(jacobian, full_matrices=True)
    null = Vt[jacobian.shape[0]:].T  # (n, n − 6)
    return null @ (null.T @ (gain * (rest - q)))


def limit_scale(qdot: Array, q: Array, lower: Array, upper: Array, velocity_limit: Array, config: DlsConfig,
                names: tuple[str, ...]) -> tuple[float, list[str]]:
    """The largest s ≤ 1 keeping s q̇ within the velocity limits and short of the position limits' margins."""
    reasons: list[str] = []
    scale = 1.0
    speed = np.abs(qdot)
    for i in np.flatnonzero(speed > velocity_limit):
        reasons.append(f"velocity limit: {names[i]} needs {speed[i]:.3g} rad/s "
                       f"> {velocity_limit[i]:.3g} rad/s")
        scale = min(scale, float(velocity_limit[i] / speed[i]))
    room_up = np.maximum(upper - config.position_margin - q, 0.0) / config.horizon  # [rad/s]
    room_down = np.maximum(q - lower - config.position_margin, 0.0) / config.horizon
    room = np.where(qdot > 0, room_up, room_down)
    for i in np.flatnonzero(speed > room):
        limit = upper[i] if qdot[i] > 0 else lower[i]
        reasons.append(f"position limit: {names[i]} at {q[i]:.4g} rad moving towards its limit "
                       f"{limit:.4g} rad")
        scale = min(scale, float(room[i] / speed[i]))
    return scale, reasons


def solve_screw(jacobian: Array, screw: object, q: Array, lower: Array, upper: Array, velocity_limit: Array,
                config: DlsConfig = DlsConfig(), names: tuple[str, ...] | None = None,
                rest: Array | None = None) -> ScrewSolution:
    """Joint velocities that realise the camera screw ξ as far as the limits and the conditioning allow.

    Args:
        jacobian: (6, n) camera-frame Jacobian at q.
        screw: (6,) commanded camera screw (v, ω) [m/s, rad/s].
        q: (n,) joint positions [rad]; lower, upper (n,) [rad]; velocity_limit (n,) [rad/s].
        config: damping and limit tuning.
        names: joint names for the reasons (default ``joint 0``, ``joint 1``, ...).
        rest: (n,) the rest posture q_r a redundant arm's null-space motion pulls toward [rad] (None: no pull).
    """
    xi = np.asarray(screw, dtype=float)
    if xi.shape != (6,) or not np.all(np.isfinite(xi)):
        raise RobotError(f"the camera screw must be 6 finite numbers (v [m/s], ω [rad/s]), got {screw!r}")
    labels = names or tuple(f"joint {i}" for i in range(jacobian.shape[1]))
    qdot, sigma_min, damping = damped_pseudo_inverse_solve(jacobian, xi, config)
    if rest is not None and jacobian.shape[1] > jacobian.shape[0]:
        qdot = qdot + null_space_velocity(jacobian, q, rest, config.posture_gain)
    reasons = []
    if damping > 0:
        reasons.append(f"near singularity: σ_min = {sigma_min:.3g} < {config.singular_threshold:.3g}, "
                       f"damping λ = {damping:.3g}")
    scale, limit_reasons = limit_scale(qdot, q, lower, upper, velocity_limit, config, labels)
    qdot = scale * qdot
    return ScrewSolution(qdot=qdot, realised=jacobian @ qdot, scale=scale, sigma_min=sigma_min,
                         damping=damping, reasons=tuple(reasons + limit_reasons))


def screw_to_qdot(robot: RobotModel, q: object, screw: object,
                  config: DlsConfig = DlsConfig()) -> ScrewSolution:
    """:func:`solve_screw` with the robot's camera Jacobian at q, its joint limits and, for a redundant arm,
    the pull toward its ready posture."""
    config_q = np.asarray(q, dtype=float)
    return solve_screw(camera_jacobian(robot, config_q), screw, config_q, robot.lower, robot.upper,
                       robot.velocity_limit, config, robot.joint_names, robot.ready_q)
