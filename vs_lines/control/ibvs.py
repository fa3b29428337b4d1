"""The classical image-based visual servoing step, written once for every IBVS law (points, (ρ, θ) lines, lines
with the laser coordinate): v = −λ L⁺ e (Espiau, Chaumette & Rives 1992; Chaumette & Hutchinson 2006).

For features s with interaction matrix L (ṡ = L v for the camera screw v = (v, ω), camera frame) and the error
e = s − s*, the camera screw v = −λ L⁺ e makes e decay as ė = −λ e wherever L has full row rank (and, when
it has more rows than columns, as ė = −λ L L⁺ e: the least-squares step). The screw is the camera's own: no
conversion to the paper's relative screw is needed (that is :mod:`vs_lines.geometry.screw`'s).

Imports numpy only.
"""

from __future__ import annotations

import numpy as np

from vs_lines.geometry.vectors import Array

#: Relative singular value below which L⁺ truncates, for every IBVS law. Lines through one point (the
#: trihedron's edges meet at the junction) leave the translation along that point's view line unseen: L has
#: rank 5, and from measured lines its sixth singular value is noise (~1e-4 of the first in the cell), which must
#: not be inverted. Point IBVS meets such small singular values only near its singular views (at the built-in
#: scenarios' taught views σ₆/σ₁ ≥ 0.1), where inverting them would amplify the error's noise as much.
IBVS_RCOND = 1e-3


def ibvs_step(L: Array, error: Array, gain: float | Array) -> Array:
    """The camera screw v = −λ L⁺ e (..., 6) [m/s, rad/s] of the IBVS law.

    Args:
        L: (..., m, 6) interaction matrix of the m features, for the camera screw (taken at the current, the
            desired or the mean features: the caller's choice).
        error: (..., m) feature error e = s − s*.
        gain: λ > 0 [1/s], a scalar or one per batch entry (...).
    """
    pinv = np.linalg.pinv(L, rcond=IBVS_RCOND)
    return -np.asarray(gain)[..., None] * (pinv @ error[..., None])[..., 0]
