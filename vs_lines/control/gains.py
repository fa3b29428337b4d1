"""Gains of the paper's laws [1/s], validated, broadcastable over a batch of runs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vs_lines.errors import ScenarioError
from vs_lines.geometry.vectors import Array
from vs_lines.validation import Spec, check_fields

#: A gain of the paper's laws: a finite number > 0 [1/s].
GAIN = Spec("float", low=0.0, open_low=True, unit="1/s")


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
