"""Robustness conditions for the ideal-camera simulator: image noise, calibration and hand-eye errors, a wrong
laser line, dropped frames and latency. The features are then measured the way the vision measures them —
from pixels, with the intrinsics the controller believes, the §4.4 orientations from the noisy lines — so the
law sees what a real camera would give it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vs_lines.errors import ScenarioError
from vs_lines.geometry.camera import project, view_line
from vs_lines.geometry.features import LineFeatures
from vs_lines.geometry.laser import LaserLine
from vs_lines.geometry.orientation import INSIDE_OCTANT, edge_orientations
from vs_lines.geometry.se3 import make_pose, so3_exp
from vs_lines.geometry.vectors import Array, cross, normalize, skew
from vs_lines.validation import Spec, check_fields, invalid

_FINITE = Spec("float")
#: Ranges of :class:`Perturbation`'s scalar fields.
PERTURBATION_FIELDS = {
    "pixel_noise_px": Spec("float", low=0.0, unit="px"),
    "focal_error": Spec("float", low=-0.5, high=0.5, open_low=True, open_high=True),
    "hand_eye_rotation_deg": Spec("float", unit="deg"),
    "hand_eye_translation_m": Spec("float", unit="m"),
    "laser_line_error_deg": Spec("float", unit="deg"),
    "drop_rate": Spec("float", low=0.0, high=1.0, open_high=True),
    "latency_steps": Spec("int", low=0),
}


@dataclass(frozen=True)
class Perturbation:
    """What differs from an ideal measurement and actuation.

    Attributes:
        pixel_noise_px: σ of Gaussian noise on every measured image point (line points, junction, spot) [px].
        focal_error: relative error of the focal length the controller believes (0.02: 2 % too long).
        principal_point_error_px: (2,) error of the believed principal point [px].
        hand_eye_rotation_deg, hand_eye_translation_m: the camera is mounted off the frame the commands are
            computed in, by a rotation about (1, 1, 1)/√3 [deg] and a translation along x [m].
        laser_line_error_deg: the learned laser line turned by this angle about its origin [deg].
        drop_rate: probability that a frame is lost and the previous measurement is used again.
        latency_steps: the controller acts on the measurement of this many cycles ago (0 or more).
    """

    pixel_noise_px: float = 0.0
    focal_error: float = 0.0
    principal_point_error_px: tuple[float, float] = (0.0, 0.0)
    hand_eye_rotation_deg: float = 0.0
    hand_eye_translation_m: float = 0.0
    laser_line_error_deg: float = 0.0
    drop_rate: float = 0.0
    latency_steps: int = 0

    def __post_init__(self) -> None:
        check_fields(self, PERTURBATION_FIELDS, ScenarioError)
        point = self.principal_point_error_px
        if not (isinstance(point, (tuple, list)) and len(point) == 2):
            raise invalid(ScenarioError, "principal_point_error_px", point, "2 finite numbers [px]")
        object.__setattr__(self, "principal_point_error_px",
                           tuple(_FINITE.check(v, "principal_point_error_px", ScenarioError) for v in point))

    @property
    def measures_from_pixels(self) -> bool:
        """Whether features must be re-measured from (noisy, miscalibrated) pixels."""
        return self.pixel_noise_px > 0 or self.focal_error != 0 or any(self.principal_point_error_px)

    def believed_K(self, K: Array) -> Array:
        """The intrinsics the controller uses (3, 3)."""
        believed = K.copy()
        believed[:2, :2] *= 1.0 + self.focal_error
        believed[:2, 2] += self.principal_point_error_px
        return believed

    def T_camera_command(self) -> Array:
        """The pose (4, 4) of the frame the commands are computed in, in the true camera frame (hand-eye error)."""
        axis = np.ones(3) / np.sqrt(3.0)
        return make_pose(so3_exp(axis * np.radians(self.hand_eye_rotation_deg)),
                         np.array([self.hand_eye_translation_m, 0.0, 0.0]))

    def laser_line(self, line: LaserLine | None) -> LaserLine | None:
        """The learned laser line, turned by ``laser_line_error_deg``."""
        if line is None or self.laser_line_error_deg == 0:
            return line
        c, s = np.cos(np.radians(self.laser_line_error_deg)), np.sin(np.radians(self.laser_line_error_deg))
        return LaserLine(line.origin, np.array([[c, -s], [s, c]]) @ line.direction)


class Measured(NamedTuple):
    """What the imperfect camera gives: the features, the spot [px] and the end points (normalized, believed K)."""

    features: LineFeatures
    spot_px: Array
    points_xy: Array


def measured_features(segments_camera: tuple[Array, Array], junction_camera: Array, spot_camera: Array, K: Array,
                      perturbation: Perturbation, laser_line: LaserLine | None,
                      rng: np.random.Generator, points_camera: Array | None = None) -> Measured:
    """Features from the pixels of each line's two end points, the junction and the spot (camera-frame points,
    batched (B, n, 3), (B, 3), (B, 3)), with noise and the believed intrinsics; u from §4.4. ``points_camera``
    (B, m, 3), the point IBVS's points, are measured the same way."""
    starts, ends = segments_camera
    believed_inverse = np.linalg.inv(perturbation.believed_K(K))
    sigma = perturbation.pixel_noise_px

    def seen(points: Array) -> tuple[Array, Array]:  # pixels → noisy pixels → believed unit view lines
        with np.errstate(invalid="ignore", divide="ignore"):
            pixels = project(K, points)
        pixels = pixels + rng.normal(scale=sigma, size=pixels.shape) if sigma > 0 else pixels
        return view_line(believed_inverse, pixels), pixels

    start_rays, _ = seen(starts)
    end_rays, _ = seen(ends)
    junction_ray, _ = seen(junction_camera)
    _, spot_px = seen(spot_camera)
    h = normalize(cross(start_rays, end_rays))  # oriented as P × u: start × (end − start) ∝ start × end
    junction = junction_ray
    u = edge_orientations(h, junction, INSIDE_OCTANT)
    laser = laser_line.coordinate(spot_px) if laser_line is not None else np.full(spot_px.shape[:-1], np.nan)
    points_xy = np.full(junction.shape[:-1] + (0, 2), np.nan)
    if points_camera is not None:
        rays, _ = seen(points_camera)
        points_xy = rays[..., :2] / rays[..., 2:3]
    return Measured(LineFeatures(h=h, u=u, junction=junction, laser=laser), spot_px, points_xy)


def adjoint(T: Array) -> Array:
    """Ad_T (6, 6) mapping a screw (v, ω) expressed in frame b to frame a, T = T_ab."""
    R, t = T[:3, :3], T[:3, 3]
    out = np.zeros((6, 6))
    out[:3, :3] = R
    out[:3, 3:] = skew(t) @ R
    out[3:, 3:] = R
    return out


class Measurer:
    """Turns each cycle's ideal observation into what the controller gets: re-measured from pixels (noise,
    believed intrinsics, wrong laser line), a frame dropped now and then, and the latency.

    Args:
        perturbation: the conditions.
        K: the true intrinsics (3, 3) [px].
        laser_line: the learned laser line (before ``laser_line_error_deg``).
        batch: number of runs B.
        seed: seeds the noise and the drops (each run of a batch gets its own draws).
    """

    def __init__(self, perturbation: Perturbation, K: Array, laser_line: LaserLine | None, batch: int,
                 seed: int) -> None:
        self.perturbation, self.K, self.batch = perturbation, K, batch
        self.laser_line = perturbation.laser_line(laser_line)
        self.rng = np.random.default_rng(seed)
        self.history: list = []
        self.last = None

    def __call__(self, observation):  # Observation → Observation (typed loosely: kinematic.observe imports us)
        """The observation the controller acts on this cycle."""
        p = self.perturbation
        if p.measures_from_pixels or p.laser_line_error_deg:
            depth = observation.points_depth[..., None]
            points = np.concatenate([observation.points_xy * depth, depth], axis=-1)  # back to the camera frame
            measured = measured_features((observation.starts_camera, observation.ends_camera),
                                         observation.junction_camera, observation.spot_camera, self.K, p,
                                         self.laser_line, self.rng, points)
            seen_spot = np.where(np.isnan(observation.spot_px), np.nan, measured.spot_px)  # unseen stays unseen
            observation = observation._replace(features=measured.features, spot_px=seen_spot,
                                               points_xy=measured.points_xy)
        if p.drop_rate > 0 and self.last is not None:
            dropped = self.rng.uniform(size=self.batch) < p.drop_rate
            observation = _where(dropped, self.last, observation)
        self.last = observation
        self.history.append(observation)
        del self.history[: -(p.latency_steps + 1)]
        return self.history[0]


def _where(mask: Array, old, new):
    """Per run: the old observation where ``mask`` (B,), else the new one (fields with a leading B axis)."""
    def pick(a: Array, b: Array) -> Array:
        return np.where(mask.reshape(mask.shape + (1,) * (np.ndim(a) - 1)), a, b)

    features = LineFeatures(*(pick(getattr(old.features, f), getattr(new.features, f))
                          for f in ("h", "u", "junction", "laser")))
    fields = {name: pick(getattr(old, name), getattr(new, name)) for name in new._fields if name != "features"}
    return new._replace(features=features, **fields)
