"""Gains of the paper's laws [1/s], validated, broadcastable over a batch of runs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vs_lines.errors import ScenarioError
from vs_lines.geometry.vectors import Array
from vs_lines.validation import Spec, check_fields

#: A gain of the paper's laws: a finite number > 0 [1/s].
GAIN = Spec("float", low=0.0, open_low=True, unit="1/s")
#: Every law's nominal time constant, instead of the gains (:func:`time_constant_gains`): ≥ 1 ms [s].
TIME_CONSTANT = Spec("float", low=1e-3, unit="s")  # ≥ 1 ms: shorter, the derived gains (1/τ) overflow


def broadcast_gain(mu: float | Array) -> Array:
    """A scalar or per-run (...,) gain shaped to multiply (..., 3) vectors."""
    if isinstance(mu, (int, float)):
        return mu  # type: ignore[return-value]
    gain = np.asarray(mu, dtype=float)
    return gain[..., None] if gain.ndim else gain


@dataclass(frozen=True)
class Gains:
    """μ_u (rotation, eq 43), μ_h (translation, eqs 45-49) and μ_l (depth, eq 53), all > 0 [1/s]."""

    mu_u: float = 0.8
    mu_h: float = 1.0
    mu_l: float = 1.0

    def __post_init__(self) -> None:
        check_fields(self, dict.fromkeys(("mu_u", "mu_h", "mu_l"), GAIN), ScenarioError)


def time_constant_gains(time_constant_s: float, line_depths_m: Array) -> Gains:
    """The gains that give the paper's law the time constant τ on every DoF at the taught pose, as the
    baselines' λ = 1/τ gives theirs (exponential decay of each error, e^(−t/τ)).

    Linearised at the taught pose (u̲_i = u̲_i*, h̲_i = h̲_i*), for the orthogonal trihedron:

    - rotation, eq (43): θ̇ = −μ_u Σ_i (I − u̲_i u̲_iᵀ) θ = −2 μ_u θ (Σ_i u̲_i u̲_iᵀ = I), so μ_u = 1/(2τ);
    - translation, eq (49): a camera offset δ [m] gives ε_i = h̲_iᵀ δ / h_i (h_i the line's depth), so
      δ̇ = −μ_h M δ with M = Σ_i h̲_i h̲_iᵀ / h_i, whose two non-zero eigenvalues (across the junction's view
      line, which every h̲_i is normal to) sum to trace M = Σ_i 1/h_i: μ_h = 2 / (τ Σ_i 1/h_i) makes their
      mean 1/τ (both are 1/τ for the symmetric view along (−1, −1, −1));
    - depth, eq (53) with the identified k: ṡ = −μ_l (s − s*), so μ_l = 1/τ.

    Args:
        time_constant_s: τ > 0 [s].
        line_depths_m: (3,) depths h_i* of the three edge lines at the taught pose [m].
    """
    tau = TIME_CONSTANT.check(time_constant_s, "time_constant", ScenarioError)
    depths = np.asarray(line_depths_m, dtype=float)
    if depths.shape != (3,) or not np.all(np.isfinite(depths) & (depths > 0)):
        raise ScenarioError(f"line depths must be 3 finite numbers > 0 [m], got {line_depths_m!r}")
    return Gains(mu_u=0.5 / tau, mu_h=2.0 / (tau * float(np.sum(1.0 / depths))), mu_l=1.0 / tau)
