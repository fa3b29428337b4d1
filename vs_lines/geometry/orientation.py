"""3D orientations of the trihedron edges from one image (§4.4): the three image lines h̲_i and the view line
u̲_l of the junction.

Notation (camera frame, x right, y down, z forward): u̲_l the unit view-line direction of the junction, h̲_i the
unit normal of the interpretation plane of edge i oriented as in eq (55), h̲_i ∝ u̲_l × u̲_i, and
v̲_i = h̲_i × u̲_l the unit direction, orthogonal to u̲_l, in which edge i leaves the junction in the image
(v̲_i ∝ u̲_i − (u̲_iᵀu̲_l) u̲_l). The paper writes v̲_i = u̲_l × h̲_i, the opposite vector: with eq (55) its
sin θ_i > 0 would put every edge on the wrong side of the junction; the dot products below do not change.
Each edge is

    u̲_i = cos θ_i u̲_l + sin θ_i v̲_i,   sin θ_i > 0   (θ_i the angle from the junction's view line to edge i).

Orthogonality u̲_i ᵀu̲_j = 0 (i ≠ j) gives cot θ_i cot θ_j = −v̲_iᵀv̲_j =: −d_ij, hence, with i ± 1 modulo 3,

    cos² θ_i = −d_{i−1,i} d_{i,i+1} / (d_{i−1,i+1} − d_{i−1,i} d_{i,i+1}),
    sin² θ_i =  d_{i−1,i+1}        / (d_{i−1,i+1} − d_{i−1,i} d_{i,i+1}),

and cos θ_i = ε √cos² θ_i with one sign ε for the three edges when the faces are opaque (§4.4). This corrects
the extracted text, which swaps cos and sin and drops the minus sign. Both are in [0, 1] exactly when
d₁₂ d₂₃ d₃₁ < 0: all three d_ij < 0 or exactly one. Seen from inside the octant (the concave corner), the
edges come towards the camera: ε = −1 (:data:`INSIDE_OCTANT`), and every d_ij < 0 (image angles above 90°).

Where the paper is silent:

- "every d_ij < 0" is the in-octant test, and the formulas do not enforce it. From an octant with one or two
  negative coordinates a view with exactly one d_ij < 0 (two image angles below 90°, one above) still gives
  three unit, orthogonal — and wrong — directions. :func:`edge_orientations` therefore returns NaN unless
  every d_ij < ``OCTANT_MARGIN`` (:func:`inside_octant`), and the loop stops (``lost_features``) with a message
  rather than servo on them.
- The opposite, (−, −, −) octant has the same d_ij (they do not change when u̲_l does sign): there the edges
  point away from the camera (ε = +1, :data:`OPPOSITE_OCTANT`), the three plates are seen from behind as a
  convex corner, and its image is one the concave corner also gives. The two readings ε = ±1 of one image are
  mirror images of each other, reflected through the plane ⊥ u̲_l, so their triples have opposite handedness
  (det[u̲_1, u̲_2, u̲_3] = ±1 with the edges in the tracker's order). One image cannot tell them apart; the
  taught image can: the part is rigid, so a current reading whose handedness differs from the taught one's
  (:func:`mirrored_view`) is the other side of the corner. The loop refuses it with the status
  ``ambiguous_view`` instead of servoing on mirrored directions.
"""

from __future__ import annotations

import numpy as np

from vs_lines.geometry.vectors import Array, cross, dot, normalize

#: ε of §4.4 for a concave corner seen from inside the octant: the edges point towards the camera.
INSIDE_OCTANT = -1.0
#: ε of §4.4 for the corner seen from the opposite, (−, −, −) octant, where it is convex: the edges point away.
OPPOSITE_OCTANT = 1.0
#: Image noise near a singular view (a plate's plane through the optical centre, two image lines nearly
#: collinear) can push cos² θ_i or sin² θ_i slightly below 0; within this margin they are clipped to 0.
NOISE_MARGIN = 0.02


#: How far above 0 a d_ij may be measured and the view still count as inside the octant: at the octant's
#: boundary (a plate's plane through the optical centre) an image angle passes 90°, where d_ij = 0 and noise
#: decides its sign.
OCTANT_MARGIN = 0.02

_PREVIOUS, _NEXT = np.array([2, 0, 1]), np.array([1, 2, 0])  # i − 1 and i + 1 modulo 3


def image_angle_cosines(h: Array, junction: Array) -> Array:
    """d_{i,i+1} = v̲_iᵀv̲_{i+1} (..., 3): the cosines of the image angles between the edges at the junction."""
    v = normalize(cross(h, normalize(junction)[..., None, :]))
    return dot(v, v[..., _NEXT, :])


def inside_octant(h: Array, junction: Array) -> Array:
    """(...) True where the view is from inside the trihedron's octant: every image angle above 90°, i.e.
    every d_ij < 0 (to ``OCTANT_MARGIN``)."""
    return np.asarray((image_angle_cosines(h, junction) < OCTANT_MARGIN).all(-1))


def edge_orientations(h: Array, junction: Array, epsilon: float = INSIDE_OCTANT) -> Array:
    """Unit edge directions u̲_i (..., 3, 3) from the normals h̲_i (..., 3, 3) (eq 55 orientation) and the
    junction view line u̲_l (..., 3); NaN where the three image lines do not form a valid junction (cos² θ_i
    or sin² θ_i below −``NOISE_MARGIN``) or the view is not from inside the octant (some d_ij ≥
    ``OCTANT_MARGIN``: an image angle under 90°, see the module's note).

    With c_i = d_{i,i+1}, the three products are d_{i,i+1} = c_i, d_{i−1,i} = c_{i−1}, d_{i−1,i+1} = c_{i+1};
    sin² θ_i = 1 − cos² θ_i, so u̲_i is unit once cos² θ_i is clipped to [0, 1]."""
    u_l = normalize(junction)[..., None, :]  # (..., 1, 3)
    v = normalize(cross(h, u_l))  # (..., 3, 3)
    c = dot(v, v[..., _NEXT, :])  # (..., 3) c_i = v̲_iᵀv̲_{i+1} (as image_angle_cosines, v reused below)
    product = c[..., _PREVIOUS] * c  # d_{i−1,i} d_{i,i+1}
    denominator = c[..., _NEXT] - product  # d_{i−1,i+1} − d_{i−1,i} d_{i,i+1}
    cos2 = -product / np.where(denominator == 0.0, np.nan, denominator)  # NaN: no junction, and no warning
    valid = (cos2 >= -NOISE_MARGIN) & (cos2 <= 1.0 + NOISE_MARGIN)  # sin² θ_i = 1 − cos² θ_i ≥ −margin
    cos2 = np.minimum(np.maximum(cos2, 0.0), 1.0)
    u = (epsilon * np.sqrt(cos2))[..., None] * u_l + np.sqrt(1.0 - cos2)[..., None] * v
    junction_valid: Array = np.asarray(valid.all(-1) & (c < OCTANT_MARGIN).all(-1))
    return np.where(junction_valid[..., None, None], u, np.nan)


def handedness(u: Array) -> Array:
    """(...) sign of det[u̲_1, u̲_2, u̲_3] = u̲_1ᵀ(u̲_2 × u̲_3) for three edge directions (..., 3, 3): +1 for a
    right-handed triple, −1 for its mirror image; NaN where a direction is not finite."""
    return np.sign(dot(u[..., 0, :], cross(u[..., 1, :], u[..., 2, :])))


def mirrored_view(u: Array, u_taught: Array) -> Array:
    """(...) True where three edge directions (..., 3, 3), read with the taught ε, have the opposite handedness
    of the taught ones (..., 3, 3): the image is the corner seen from the other side (see the module's note),
    the ambiguous view. False where either is not finite, and for line sets of other than three lines."""
    if u.shape[-2] != 3 or u_taught.shape[-2] != 3:
        return np.zeros(u.shape[:-2], dtype=bool)
    with np.errstate(invalid="ignore"):
        return np.asarray(handedness(u) * handedness(u_taught) < 0)
