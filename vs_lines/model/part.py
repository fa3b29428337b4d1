"""The observed object of the ideal-camera simulator: a rigid set of 3D line segments and, for the laser,
planar faces. Everything in the part frame [m].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from vs_lines import settings
from vs_lines.errors import GeometryError
from vs_lines.geometry.faces import FacePlanes, face_planes
from vs_lines.geometry.vectors import Array


@dataclass(frozen=True)
class LineSet:
    """n rigidly linked oriented line segments, start → end (for a trihedron: outward from the junction).

    Attributes:
        starts: (n, 3) segment starts [m].
        ends: (n, 3) segment ends [m]; the visible part of line i, used for the field of view.
        junction: (3,) common point of the lines [m], or None (then there is no laser depth control).
        faces: (m, 3, 3) parallelogram faces (corner, edge a, edge b) [m] that the laser spot can land on.
    """

    starts: Array
    ends: Array
    junction: Array | None = None
    faces: Array = field(default_factory=lambda: np.zeros((0, 3, 3)))

    def __post_init__(self) -> None:
        starts, ends = np.asarray(self.starts, float), np.asarray(self.ends, float)
        faces = np.asarray(self.faces, float).reshape(-1, 3, 3)
        if starts.ndim != 2 or starts.shape[1] != 3 or ends.shape != starts.shape or len(starts) < 1:
            raise GeometryError(f"starts and ends must both have shape (n, 3), n ≥ 1; got {starts.shape}, {ends.shape}")
        if np.any(np.linalg.norm(ends - starts, axis=1) <= 1e-9):
            raise GeometryError("each line segment needs distinct start and end points")
        if not (np.all(np.isfinite(starts)) and np.all(np.isfinite(ends)) and np.all(np.isfinite(faces))):
            raise GeometryError("line set coordinates must be finite")
        if len(faces) and np.any(np.linalg.norm(np.cross(faces[:, 1], faces[:, 2]), axis=1) <= 1e-12):
            raise GeometryError("each face needs two non-parallel, non-zero edges (corner, edge a, edge b)")
        object.__setattr__(self, "starts", starts)
        object.__setattr__(self, "ends", ends)
        object.__setattr__(self, "faces", faces)
        if self.junction is not None:
            object.__setattr__(self, "junction", np.asarray(self.junction, float).reshape(3))

    @cached_property
    def points(self) -> Array:
        """(m, 3) the distinct segment end points (for a trihedron: the junction and the three edge ends) [m]."""
        return np.unique(np.round(np.vstack([self.starts, self.ends]), 12), axis=0)

    @cached_property
    def directions(self) -> Array:
        """(n, 3) unit directions, start → end."""
        d = self.ends - self.starts
        return d / np.linalg.norm(d, axis=1, keepdims=True)

    @cached_property
    def planes(self) -> FacePlanes:
        """The faces, precomputed for the laser's ray cast."""
        return face_planes(self.faces)

    @cached_property
    def key_points(self) -> Array:
        """(2n + m [+ 1], 3) the starts, the ends, :attr:`points` and the junction (if any), stacked so that a
        simulator transforms them in one product [m]."""
        junction = [] if self.junction is None else [self.junction[None]]
        return np.vstack([self.starts, self.ends, self.points, *junction])


def orthogonal_trihedron(plate_size: float = settings.PLATE_SIZE_M.default) -> LineSet:
    """The welding junction of §4.1: edges along the part's +x, +y, +z from the junction at the origin, and the
    three square plates (quadrants of the planes z = 0, x = 0, y = 0) of side ``plate_size`` [m]."""
    if not np.isfinite(plate_size) or plate_size <= 0:
        raise GeometryError(f"plate_size must be > 0 [m], got {plate_size}")
    axes = np.eye(3) * plate_size
    faces = np.stack([np.stack([np.zeros(3), axes[a], axes[b]]) for a, b in ((0, 1), (1, 2), (2, 0))])
    return LineSet(starts=np.zeros((3, 3)), ends=axes, junction=np.zeros(3), faces=faces)
