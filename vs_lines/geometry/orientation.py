"""3D orientations of the trihedron edges from one image (§4.4): the three image lines h̲_i and the view line
u̲_l of the junction.

Notation (camera frame): u̲_l the unit view-line direction of the junction, h̲_i the unit normal of the
interpretation plane of edge i oriented as in eq (55), h̲_i ∝ u̲_l × u̲_i, and v̲_i = h̲_i × u̲_l the unit
direction, orthogonal to u̲_l, in which edge i leaves the junction in the image. Each edge is

    u̲_i = cos θ_i u̲_l + sin θ_i v̲_i,   sin θ_i > 0.

Orthogonality u̲_i ᵀu̲_j = 0 (i ≠ j) gives cot θ_i cot θ_j = −v̲_iᵀv̲_j =: −d_ij, hence, with i ± 1 modulo 3,

    cos² θ_i = −d_{i−1,i} d_{i,i+1} / (d_{i−1,i+1} − d_{i−1,i} d_{i,i+1}),
    sin² θ_i =  d_{i−1,i+1}        / (d_{i−1,i+1} − d_{i−1,i} d_{i,i+1}),

and cos θ_i = ε √cos² θ_i with one sign ε for the three edges when the faces are opaque (§4.4). This corrects
the extracted text, which swaps cos and sin and drops the minus sign. Seen from inside the octant (the concave
corner), the edges come towards the camera: ε = −1, and every d_ij < 0 (image angles above 90°).
"""

from __future__ import annotations

import numpy as np

from vs_lines.geometry.vectors import Array, cross, normalize

#: ε of §4.4 for a concave corner seen from inside the octant: the edges point towards the camera.
INSIDE_OCTANT = -1.0
#: Image noise near a singular view (a plate's plane through the optical centre, two image lines nearly
#: collinear) can push cos² θ_i or sin² θ_i slightly below 0; within this margin they are clipped to 0.
NOISE_MARGIN = 0.02


_PREVIOUS, _NEXT = np.array([2, 0, 1]), np.array([1, 2, 0])  # i − 1 and i + 1 modulo 3
_LINES = np.arange(3)


def edge_orientations(h: Array, junction: Array, epsilon: float = INSIDE_OCTANT) -> Array:
    """Unit edge directions u̲_i (..., 3, 3) from the normals h̲_i (..., 3, 3) (eq 55 orientation) and the
    junction view line u̲_l (..., 3); NaN where the three image lines do not form a valid junction (cos² θ_i
    or sin² θ_i below −``NOISE_MARGIN``: some image angle clearly under 90°)."""
    u_l = normalize(junction)[..., None, :]  # (..., 1, 3)
    v = normalize(cross(h, u_l))  # (..., 3, 3)
    d = v @ np.swapaxes(v, -1, -2)  # (..., 3, 3) d_ij = v̲_iᵀv̲_j
    d_prev = d[..., _LINES, _PREVIOUS]  # d_{i−1,i}
    d_next = d[..., _LINES, _NEXT]  # d_{i,i+1}
    d_across = d[..., _PREVIOUS, _NEXT]  # d_{i−1,i+1}
    product = d_prev * d_next
    denominator = d_across - product
    safe = np.where(denominator == 0.0, 1.0, denominator)
    cos2, sin2 = -product / safe, d_across / safe
    valid = (denominator != 0.0) & (cos2 >= -NOISE_MARGIN) & (sin2 >= -NOISE_MARGIN)
    cos = epsilon * np.sqrt(np.clip(cos2, 0.0, 1.0))
    sin = np.sqrt(np.clip(sin2, 0.0, 1.0))
    u = normalize(cos[..., None] * u_l + sin[..., None] * v)
    return np.where(valid.all(-1)[..., None, None], u, np.nan)
