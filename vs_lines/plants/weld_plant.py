"""The cell while welding one seam, as a plant of the one loop (:mod:`vs_lines.loop.loop`), and the
seam-following law as a loop law.

Each cycle the plant measures the seam ahead of the torch (:class:`vs_lines.vision.seam.SeamTracker`: the image
line and the laser spot), turns it into a 3D seam point in the world (the image line's interpretation plane
meets the plate the laser lit, through the laser's triangulated spot: :func:`vs_lines.control.seam.
seam_point_from_laser`; the camera pose from the arm's forward kinematics) and adds it to the seam's measured
path. The laser lights the seam about 10 cm ahead of the torch, so the torch follows the path measured there
when it arrives (a look-ahead seam tracker): the measurement hands the law the measured seam frame at the torch
(:func:`vs_lines.control.seam.local_seam`). The path starts at the junction found when reaching it.

A CAD playback is the same plant with the nominal straight seam as its path and no vision.

The measurement's fields, for this law: ``features.h``/``features.u`` (1, 1, 3) the seam's image-line normal
(NaN for a playback) and its measured direction, camera frame; ``T_camera_part`` (1, 4, 4) the measured seam
frame at the torch in the camera frame (origin on the seam, columns travel, bisector, lateral).
"""

from __future__ import annotations

import numpy as np

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.spot_marker import spot_discs
from vs_lines.control.laws import LawSpec, law_spec
from vs_lines.control.measurement import Measurement, unmeasured
from vs_lines.control.seam import (
    SEAM_GAINS,
    SeamGains,
    WeldGeometry,
    laser_spot_point,
    local_seam,
    seam_point_from_laser,
    seam_screw,
)
from vs_lines.geometry.features import LineFeatures
from vs_lines.geometry.laser import laser_beam
from vs_lines.geometry.se3 import transform_points
from vs_lines.geometry.vectors import Array
from vs_lines.plants.cell_camera import Camera
from vs_lines.plants.cell_loop import CellLoopConfig
from vs_lines.plants.cell_plant import CellPlant
from vs_lines.vision import Tracker
from vs_lines.vision.seam import SeamTracker, SeamView

#: [m] the local seam is fitted to the measured points within this of the torch.
WINDOW_M = 0.01
#: [m] a measured seam point farther than this from the seam's model (the reach phase's straight line) is
#: refused: the spot fell beside the plate (past the seam's end, onto the next plate).
GATE_M = 0.008
#: [m] a path measured to within this of the seam's end is complete: the torch may finish on it once the laser
#: has passed the end.
END_TOLERANCE_M = 0.003


class SeamModel:
    """What the cell knows of one seam before welding it, world frame: its ``start`` point (3,) [m], unit
    ``direction`` and ``bisector`` (3,), ``length`` [m] from the start to its end, and the normal (3,) of the
    plate the laser lights (the model of the reach phase: a plane through the straight seam)."""

    def __init__(self, start: Array, direction: Array, bisector: Array, length: float, lit_normal: Array) -> None:
        self.start, self.direction = np.asarray(start, dtype=float), np.asarray(direction, dtype=float)
        self.bisector, self.length = np.asarray(bisector, dtype=float), float(length)
        self.lit_normal = np.asarray(lit_normal, dtype=float)

    def along(self, points: Array) -> Array:
        """[m] of points (..., 3) along the seam from its start."""
        return (np.asarray(points) - self.start) @ self.direction

    def off(self, points: Array) -> Array:
        """[m] distance of points (..., 3) from the straight seam."""
        rel = np.asarray(points) - self.start
        return np.linalg.norm(rel - (rel @ self.direction)[..., None] * self.direction, axis=-1)


class SeamPlant(CellPlant):
    """The cell welding one seam (B = 1): the eye-in-hand camera and a :class:`SeamTracker`, or (``tracker``
    None) a CAD playback of ``model``'s straight seam."""

    def __init__(self, cell: vc.Cell, robot: vr.RobotModel, camera: Camera, config: CellLoopConfig,
                 weld: WeldGeometry, model: SeamModel, tracker: SeamTracker | None, name: str) -> None:
        super().__init__(cell, robot, camera, Tracker(vc.camera_intrinsics(cell)), config)
        self.weld, self.model, self.seam_tracker, self.name = weld, model, tracker, name
        self.K = vc.camera_intrinsics(cell)
        self.laser = laser_beam(cell.config.laser.baseline_m, cell.config.laser.tilt_deg)
        self.marker = spot_discs(cell.config.laser.spot_radius_m)  #: the spot marker's discs
        ends = np.array([0.0, model.length]) if tracker is None else np.array([0.0])
        self.path = [model.start + s * model.direction for s in ends]
        self.view: SeamView | None = None
        self.refused = 0

    def measure(self, needs: frozenset[str]) -> tuple[Measurement, Array]:
        """Measure the seam ahead (vision) and hand the law the seam frame at the torch."""
        T_world_camera = vr.camera_pose(self.robot, vc.joint_positions(self.cell))
        h = np.full(3, np.nan)
        measured = True
        if self.seam_tracker is not None:
            self.image = self.camera.frame()
            self.view = self.seam_tracker.track(self.image)
            h = self.view.h
            measured = self.view.ok and self._add(self.view, T_world_camera)
        path = np.array(self.path if len(self.path) > 1 else [*self.path, self.path[0] + 0.01 * self.model.direction])
        measured = measured and len(self.path) > 1
        contact = transform_points(T_world_camera, self.weld.contact)
        complete = measured or self.model.along(path[-1]) >= self.model.length - END_TOLERANCE_M
        point, travel = local_seam(path, contact, WINDOW_M)
        R_camera_world = T_world_camera[:3, :3].T
        T = np.eye(4)
        b = self.model.bisector - (self.model.bisector @ travel) * travel
        b /= np.linalg.norm(b)
        T[:3, :3] = R_camera_world @ np.stack([travel, b, np.cross(travel, b)], axis=1)
        T[:3, 3] = R_camera_world @ (point - T_world_camera[:3, 3])
        features = LineFeatures(h[None, None], T[None, None, :3, 0], np.full((1, 3), np.nan), np.full(1, np.nan))
        spot = self.view.spot_px if self.view is not None else np.full(2, np.nan)
        extra = unmeasured(1, 1) | {"T_camera_part": T[None]}
        return Measurement(features, spot[None], **extra), np.array([complete])

    def _add(self, view: SeamView, T_world_camera: Array) -> bool:
        """Add the seam point the laser measured to the path; False when it is refused (beside the seam)."""
        spot = laser_spot_point(view.spot_px, self.K, *self.laser, *self.marker)
        normal = T_world_camera[:3, :3].T @ self.model.lit_normal
        point, direction = seam_point_from_laser(view.h, normal, spot)
        world = transform_points(T_world_camera, point)
        along = self.model.along(world)
        if self.model.off(world) > GATE_M:
            self.refused += 1
            return False
        if len(self.path) == 1:  # the first measurement: the seam from its start to here is its measured line
            direction = T_world_camera[:3, :3] @ direction * np.sign(direction @ (T_world_camera[:3, :3].T @
                                                                                  self.model.direction))
            self.path = [world + (s - along) * direction for s in np.linspace(0.0, along, 12)[:-1]]
        if self.model.along(self.path[-1]) < along <= self.model.length:  # ahead of the path, on the seam
            self.path.append(world)
        return True

    def why_lost(self, run: int) -> str:
        """What the seam's vision misses."""
        what = self.view.message if self.view is not None and self.view.message else "the seam point was refused"
        reached = self.model.along(self.path[-1])
        return (f"seam {self.name}: {what}; the path was measured to {reached * 1e3:.0f} mm of "
                f"{self.model.length * 1e3:.0f} mm: the torch stopped (nothing welded blind)")


def seam_law(weld: WeldGeometry, speed_m_s: float, gains: SeamGains = SEAM_GAINS, ramp_cycles: int = 1) -> LawSpec:
    """The seam-following law (:func:`vs_lines.control.seam.seam_screw`) at ``speed_m_s`` as a loop law: it
    reads the measured seam frame of :class:`SeamPlant`'s measurement; the speed ramps up linearly over its
    first ``ramp_cycles`` commands (a step of travel speed shakes the arm's dynamics off the seam). It drives
    the seam's image line and direction to the taught ones (the loop's image and orientation errors) and never
    settles: a weld ends when its travel budget is spent."""
    commands = [0]

    def follow_seam(current: Measurement, desired: Measurement, context: object) -> Array:
        commands[0] += 1
        speed = speed_m_s * min(1.0, commands[0] / ramp_cycles)
        T = current.T_camera_part[0]
        return seam_screw(T[:3, 3], T[:3, 0], T[:3, 1], weld, speed, gains)[None]

    return law_spec(follow_seam, controls=("orientation", "image"),
                    free="", description="follow a seam at a travel speed (weld)")
