"""The ideal sensors: a pinhole camera with optional image borders and a laser pointer rigidly linked to it.

Poses are T_part_camera (..., 4, 4): X_part = R X_camera + t. Camera frame x right, y down, z forward.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from vs_lines import settings
from vs_lines.errors import GeometryError
from vs_lines.geometry.camera import camera_matrix, in_image, project
from vs_lines.geometry.faces import FacePlanes, face_planes, first_hit
from vs_lines.geometry.laser import laser_beam
from vs_lines.geometry.se3 import transform_points
from vs_lines.geometry.vectors import Array, unit
from vs_lines.validation import Spec, check_fields

_CAMERA_FIELDS = {**settings.CAMERA, "unbounded": settings.UNBOUNDED,
                  "min_visible_fraction": settings.MIN_VISIBLE_FRACTION}
_POINT = Spec("vec3", unit="m")
#: Samples along each segment for the field-of-view test.
_FOV_SAMPLES = 16
_SAMPLES = np.linspace(0.0, 1.0, _FOV_SAMPLES)[:, None]


@dataclass(frozen=True)
class IdealCamera:
    """A pinhole camera with vertical field of view ``fovy_deg`` [deg] and a ``width``×``height`` image [px].

    With ``unbounded`` the image plane is infinite (no feature ever leaves the view). Otherwise a line is in
    view while at least ``min_visible_fraction`` of its segment projects inside the image in front of the
    camera, and the junction must be in view too.
    """

    fovy_deg: float = settings.FOVY_DEG.default
    width: int = settings.WIDTH_PX.default
    height: int = settings.HEIGHT_PX.default
    unbounded: bool = settings.UNBOUNDED.default
    min_visible_fraction: float = settings.MIN_VISIBLE_FRACTION.default
    pinhole: tuple[float, float, float, float] | None = None  #: (fx, fy, cx, cy) [px]: replaces fovy

    def __post_init__(self) -> None:
        check_fields(self, _CAMERA_FIELDS, GeometryError)
        camera_matrix(self.fovy_deg, self.width, self.height, self.pinhole)  # checks the pinhole

    @cached_property
    def K(self) -> Array:
        """Intrinsics (3, 3) [px]."""
        return camera_matrix(self.fovy_deg, self.width, self.height, self.pinhole)

    def sees(self, points_camera: Array) -> Array:
        """True where camera-frame points (..., 3) are in front of the camera and inside the image."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.sees_unguarded(points_camera)

    def sees_unguarded(self, points_camera: Array) -> Array:
        """:meth:`sees` without its own ``np.errstate`` (it costs microseconds), for callers inside one."""
        front = points_camera[..., 2] > 1e-9
        return front & (self.unbounded | in_image(project(self.K, points_camera), self.width, self.height))

    def lines_in_view(self, starts_camera: Array, ends_camera: Array) -> Array:
        """Per line (..., n): True while enough of its segment (start, end in the camera frame) is in view."""
        s = _SAMPLES
        samples = starts_camera[..., None, :] * (1.0 - s) + ends_camera[..., None, :] * s  # (..., n, S, 3)
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.sees_unguarded(samples).mean(-1) >= self.min_visible_fraction


@dataclass(frozen=True)
class LaserPointer:
    """A laser beam rigidly linked to the camera: ``origin`` [m] and ``direction`` in the camera frame (default:
    the cell's mount, see :meth:`mounted`)."""

    origin: Array = field(default_factory=lambda: LaserPointer.mounted().origin)
    direction: Array = field(default_factory=lambda: LaserPointer.mounted().direction)

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", _POINT.check(self.origin, "origin", GeometryError))
        object.__setattr__(self, "direction", unit(self.direction, "direction"))

    @classmethod
    def mounted(cls, baseline_m: float = settings.LASER_BASELINE_M.default,
                tilt_deg: float = settings.LASER_TILT_DEG.default) -> LaserPointer:
        """The pointer ``baseline_m`` [m] along the camera's +x axis, tilted by ``tilt_deg`` [deg] about its y
        axis towards the optical axis (:func:`vs_lines.geometry.laser.laser_beam`), both validated."""
        baseline_m = settings.LASER_BASELINE_M.check(baseline_m, "baseline_m", GeometryError)
        tilt_deg = settings.LASER_TILT_DEG.check(tilt_deg, "tilt_deg", GeometryError)
        return cls(*laser_beam(baseline_m, tilt_deg))

    def cast(self, T_part_camera: Array, faces: Array | FacePlanes) -> Array:
        """The spot (..., 3) in the part frame [m]: the nearest hit of the beam on a face; NaN if it misses.

        Faces (m, 3, 3) are parallelograms (corner, edge a, edge b) in the part frame, or their precomputed
        :class:`~vs_lines.geometry.faces.FacePlanes` (``LineSet.planes``).
        """
        return transform_points(T_part_camera, self.cast_camera(T_part_camera, faces))

    def cast_camera(self, T_part_camera: Array, faces: Array | FacePlanes) -> Array:
        """:meth:`cast`, the spot given in the camera frame [m] (it lies on the beam: origin + distance · d)."""
        planes = faces if isinstance(faces, FacePlanes) else face_planes(faces)
        R = T_part_camera[..., :3, :3]
        distance = first_hit(R @ self.origin + T_part_camera[..., :3, 3], R @ self.direction, planes)
        return self.origin + distance[..., None] * self.direction
