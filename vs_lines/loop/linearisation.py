"""The kinematic closed loop linearised at the taught pose, by central finite differences of the real loop:
camera pose → exact features (:func:`vs_lines.kinematic.observe.observe`) → law → camera screw.

The state is the camera's offset δ = (t, θ) ∈ se(3) from the taught pose, in the taught camera frame (x right,
y down, z forward; [m], [rad]): T_part_camera = T* exp(δ). The ideal camera moves as Ṫ = T ξ̂ for the camera
screw ξ = (v, ω), so δ̇ = ξ(δ) + O(‖δ‖²) and the loop's Jacobian is A = ∂ξ/∂δ at δ = 0 (6, 6): its
eigenvalues are −1/τ of the loop's modes, and its block ∂ω/∂t tells whether the translation error drives
the rotation (the paper's eq (43) gives ∂ω/∂t = 0).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vs_lines.control.laws import LawContext
from vs_lines.geometry.se3 import se3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.observe import observe
from vs_lines.kinematic.plant import measurement_of
from vs_lines.kinematic.sensors import LaserPointer
from vs_lines.plants.kinematic_run import KinematicSetup, teach_with_floor

#: Central-difference step on each DoF of δ [m or rad]: the law's O(‖δ‖²) terms cost O(step) in A.
STEP = 1e-6


class Linearisation(NamedTuple):
    """The loop's Jacobian at the taught pose and what the issue asks of it."""

    jacobian: Array  #: (6, 6) A = ∂ξ/∂δ, rows (v, ω) [m/s, rad/s], columns (t, θ) [m, rad]
    rates: Array  #: (6,) −eig(A), sorted ascending [1/s] (complex where the modes oscillate)
    coupling: float  #: ‖∂ω/∂t‖₂ / ‖∂ω/∂θ‖₂: how much the translation error drives the rotation [rad/s per m / 1/s]


def closed_loop_jacobian(setup: KinematicSetup, T_part_desired: Array, step: float = STEP) -> Array:
    """A = ∂ξ/∂δ (6, 6) of ``setup``'s law at ``T_part_desired`` (4, 4), taught as a run is taught, with the
    schedule's weights on (w_h = w_l = 1, the state every schedule has latched at the goal)."""
    taught = teach_with_floor(setup, T_part_desired)
    context = LawContext(setup.gains, setup.baseline, taught.teaching.k,
                         depth_weighted=setup.translation_law == "depth_weighted")
    offsets = np.concatenate([np.eye(6), -np.eye(6)]) * step  # (12, 6): +δ_j then −δ_j
    T = T_part_desired @ se3_exp(offsets)
    laser = setup.laser or LaserPointer()
    obs = observe(T, setup.lines, setup.camera, laser, taught.teaching.laser_line)
    desired = taught.desired
    current = measurement_of(obs, setup.law.needs, setup.camera, laser)
    screw = setup.law.command(current, desired, context).screw  # (12, 6)
    return ((screw[:6] - screw[6:]) / (2.0 * step)).T


def linearise(setup: KinematicSetup, T_part_desired: Array, step: float = STEP) -> Linearisation:
    """The loop's Jacobian, its rates −eig(A) and the coupling ‖∂ω/∂t‖ / ‖∂ω/∂θ‖ at the taught pose."""
    A = closed_loop_jacobian(setup, T_part_desired, step)
    eigenvalues = np.sort_complex(-np.linalg.eigvals(A))
    rates: Array = eigenvalues.real if np.allclose(eigenvalues.imag, 0.0) else eigenvalues
    coupling = float(np.linalg.norm(A[3:, :3], 2) / np.linalg.norm(A[3:, 3:], 2))
    return Linearisation(A, rates, coupling)
