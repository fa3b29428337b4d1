"""Binormalized Plücker coordinates of a 3D line (Definition 1, Proposition 1, eqs 9 and 13-19).

Notation (paper ↔ code), all in the frame the line is expressed in (the camera frame unless told otherwise):

=========  ==========  ====================================================================  ======
paper      code        meaning                                                               unit
=========  ==========  ====================================================================  ======
u̲          ``u``       unit direction of the oriented line                                   --
h          ``moment``  Plücker moment P × u for any point P of the line (eq 9)               m
h̲          ``h``       unit normal of the interpretation plane, h / ‖h‖ (eq 16: the image)   --
h          ``depth``   ‖h‖, the distance from the origin (optical centre) to the line        m
H          ``closest_point()``  the point of the line closest to the origin, depth·u × h̲     m
=========  ==========  ====================================================================  ======
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vs_lines.errors import GeometryError
from vs_lines.geometry.screw import PAPER_FROM_CAMERA
from vs_lines.geometry.vectors import Array, as_vector3, cross, norm, skew, unit

#: Tolerance on the constraints ‖u‖ = ‖h‖ = 1 and uᵀh = 0 (eqs 17-18).
CONSTRAINT_TOL = 1e-9
#: Lines closer than this to the origin [m] are taken as passing through the optical centre (degenerate).
MIN_DEPTH = 1e-12


def check_rotation(R: object, name: str = "R") -> Array:
    """R as a (3, 3) rotation matrix (orthonormal, det +1 within 1e-9), or a :class:`GeometryError`."""
    matrix = np.asarray(R, dtype=float)
    if matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
        raise GeometryError(f"{name} must be a finite (3, 3) rotation matrix, got shape {matrix.shape}")
    if np.abs(matrix.T @ matrix - np.eye(3)).max() > 1e-9 or np.linalg.det(matrix) < 0:
        raise GeometryError(f"{name} must be a rotation matrix (RᵀR = I, det R = +1)")
    return matrix


@dataclass(frozen=True)
class BinormalizedLine:
    """An oriented 3D line as (h̲, u̲, depth), Proposition 1 (eq 19).

    Attributes:
        u: (3,) unit direction.
        h: (3,) unit normal of the interpretation plane, orthogonal to ``u``.
        depth: distance from the origin to the line [m], > 0.
    """

    u: Array
    h: Array
    depth: float

    def __post_init__(self) -> None:
        u = as_vector3(self.u, "u")
        h = as_vector3(self.h, "h")
        depth = float(self.depth)
        if abs(np.linalg.norm(u) - 1.0) > CONSTRAINT_TOL or abs(np.linalg.norm(h) - 1.0) > CONSTRAINT_TOL:
            raise GeometryError(f"u and h must be unit vectors (eq 18), got ‖u‖={np.linalg.norm(u)}, "
                                f"‖h‖={np.linalg.norm(h)}")
        if abs(float(u @ h)) > CONSTRAINT_TOL:
            raise GeometryError(f"u and h must be orthogonal (eq 17), got uᵀh={float(u @ h):.3e}")
        if not np.isfinite(depth) or depth <= MIN_DEPTH:
            raise GeometryError(f"depth must be finite and > 0 (a line through the optical centre is "
                                f"degenerate), got {depth}")
        u.setflags(write=False)
        h.setflags(write=False)
        object.__setattr__(self, "u", u)
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "depth", depth)

    @classmethod
    def from_plucker(cls, u: object, moment: object) -> BinormalizedLine:
        """From Plücker coordinates (u, h) = (u, depth·h̲) (eqs 6-8, 13).

        Projective coordinates are accepted: both vectors are divided by ‖u‖. They must satisfy the Klein
        quadric constraint uᵀh = 0 (eq 5) to 1e-9 relative.
        """
        direction = as_vector3(u, "u")
        m = as_vector3(moment, "moment")
        scale = float(np.linalg.norm(direction))
        if scale <= 1e-12:
            raise GeometryError(f"u must be non-zero to define a line, got {direction.tolist()}")
        direction, m = direction / scale, m / scale
        depth = float(np.linalg.norm(m))
        if depth <= MIN_DEPTH:
            raise GeometryError("the line passes through the optical centre (moment = 0): degenerate in "
                                "computer vision, see the paper's working assumption after eq (10)")
        if abs(float(direction @ m)) > CONSTRAINT_TOL * max(1.0, depth):
            raise GeometryError(f"u and the moment must be orthogonal (eq 5), got uᵀh={float(direction @ m):.3e}")
        h = m / depth
        return cls(u=direction, h=h - (h @ direction) * direction, depth=depth)

    @classmethod
    def from_point_direction(cls, point: object, direction: object) -> BinormalizedLine:
        """The line through ``point`` [m] oriented by ``direction`` (any non-zero length), eq (9)."""
        p = as_vector3(point, "point")
        d = unit(direction, "direction")
        return cls.from_plucker(d, np.cross(p, d))

    @classmethod
    def from_points(cls, p: object, q: object) -> BinormalizedLine:
        """The line through points p and q [m], oriented from p to q, in the frame the points are given in."""
        first = as_vector3(p, "p")
        second = as_vector3(q, "q")
        if np.linalg.norm(second - first) <= 1e-12 * max(1.0, float(np.linalg.norm(first))):
            raise GeometryError(f"p and q must be distinct points to define a line, got {first.tolist()} twice")
        return cls.from_point_direction(first, second - first)

    @property
    def moment(self) -> Array:
        """The Plücker moment depth·h̲ = P × u [m] (eqs 9, 13)."""
        return self.depth * self.h

    def closest_point(self) -> Array:
        """Remark 2: H = depth · u × h̲, the point of the line closest to the origin [m]."""
        return self.depth * np.cross(self.u, self.h)

    def as_vector(self) -> Array:
        """The 7-vector (h̲, u̲, depth) of eq (19), the order of :meth:`interaction_matrix`'s rows."""
        return np.concatenate([self.h, self.u, [self.depth]])

    def transformed(self, R: object, t: object) -> BinormalizedLine:
        """The same line in a frame where X_new = R X + t (u' = R u, h' = R h + t × u')."""
        rotation = check_rotation(R)
        translation = as_vector3(t, "t")
        u_new = rotation @ self.u
        return BinormalizedLine.from_plucker(u_new, rotation @ self.moment + np.cross(translation, u_new))

    def interaction_matrix_paper(self) -> Array:
        """Eq (30): d/dt (h̲, u̲, depth) = L (V, Ω) for the paper's relative screw; shape (7, 6)."""
        u_cross_h = np.cross(self.u, self.h)
        matrix = np.zeros((7, 6))
        matrix[0:3, 0:3] = -np.outer(u_cross_h, self.h) / self.depth
        matrix[0:3, 3:6] = -skew(self.h)
        matrix[3:6, 3:6] = -skew(self.u)
        matrix[6, 0:3] = u_cross_h
        return matrix

    def interaction_matrix(self) -> Array:
        """d/dt (h̲, u̲, depth) = L @ (v, ω) for the camera screw (v, ω) in this frame; shape (7, 6).

        Eq (30) composed with the screw sign of :mod:`vs_lines.geometry.screw` (the paper's screw is minus
        the camera's).
        """
        return self.interaction_matrix_paper() @ PAPER_FROM_CAMERA


def plucker_arrays(points: Array, directions: Array) -> tuple[Array, Array, Array]:
    """Vectorised :meth:`BinormalizedLine.from_point_direction` for the simulators' hot loops.

    Args:
        points: (..., 3) a point of each line [m].
        directions: (..., 3) unit directions.

    Returns:
        u (..., 3), h̲ (..., 3) and depth (...) [m]. Depth 0 (a line through the origin) gives NaN h̲: the
        caller reports it, as it cannot be represented (working assumption after eq 10).
    """
    moment = cross(points, directions)
    depth = norm(moment)
    with np.errstate(invalid="ignore", divide="ignore"):
        h = moment / depth[..., None]
    return directions, h, depth
