"""The MuJoCo cell as a plant of the one loop: render the eye-in-hand image (with the camera's imaging),
track the trihedron and the spot, hand the law its features; apply a camera screw through damped least
squares and one control period of physics.

What the baselines need beyond the lines comes from the same frame and the cell's calibrated laser
(:mod:`vs_lines.control.estimates`): the paper's law never uses it.
"""

from __future__ import annotations

import time
from collections import deque

import numpy as np

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.control import estimates
from vs_lines.control.measurement import Measurement
from vs_lines.geometry.features import LineFeatures
from vs_lines.geometry.laser import laser_beam
from vs_lines.geometry.motion import propagate_directions
from vs_lines.geometry.orientation import inside_octant
from vs_lines.geometry.vectors import Array
from vs_lines.plants.cell_camera import Camera
from vs_lines.plants.cell_loop import CellLoopConfig
from vs_lines.vision import Tracker, VisionResult


def vision_measurement(cell: vc.Cell, K: Array, features: LineFeatures, spot_px: Array,
                       needs: frozenset[str]) -> Measurement:
    """:func:`vs_lines.control.estimates.vision_measurement` with the cell's calibrated laser and part."""
    laser = cell.config.laser
    return estimates.vision_measurement(K, features, spot_px, needs, laser_beam(laser.baseline_m, laser.tilt_deg),
                                        cell.config.part.plate_size)


def _orientation_failure(vision: VisionResult | None) -> str:
    """Why §4.4 gave no edge directions: a view from outside the octant, or a singular one."""
    if vision is not None and np.isfinite(vision.features.h).all() and not inside_octant(
            vision.features.h, vision.features.junction):
        return "the view is outside the trihedron's octant (§4.4: an image angle under 90°)"
    return "edge orientations not computable (§4.4: a plate's plane through the optical centre)"


class CellPlant:
    """The live cell with its Pinocchio twin, a camera and a tracker, for one run (B = 1).

    Counts what the summary reports: cycles whose u̲_i were predicted by eq (20) because §4.4 is singular
    (a plate's plane through the optical centre), cycles without the laser spot (depth control paused).
    """

    batch = 1

    def __init__(self, cell: vc.Cell, robot: vr.RobotModel, camera: Camera, tracker: Tracker,
                 config: CellLoopConfig) -> None:
        self.cell, self.robot, self.camera, self.tracker, self.config = cell, robot, camera, tracker, config
        #: render: the draw in the GL thread (ahead of the vision when the camera renders ahead); frame: the
        #: loop's own time for the frame (waiting for the draw, imaging)
        self.timing: dict[str, list[float]] = {"render": [], "frame": [], "vision": [], "robot": [], "physics": []}
        self.image: np.ndarray | None = None
        self.vision: VisionResult | None = None
        self.held = self.held_total = self.laser_missing = 0
        self.self_occlusion = ""
        self._previous: tuple[Array, Array] | None = None  # (u̲ used, screw applied) of the last cycle
        self.latency = camera.delay  #: cycles from a frame being taken to its measurement
        #: the camera's true poses (T_world_camera) at the last cycles' frames, the oldest the one measured now
        self._poses: deque[Array] = deque(maxlen=self.latency + 1)

    @property
    def taken_pose(self) -> Array:
        """T_world_camera (4, 4) where the frame measured this cycle was taken (the simulator's truth, for
        recordings and reports only)."""
        return self._poses[0] if self._poses else vc.camera_pose(self.cell)

    def odometry(self) -> Array:
        """(1, 4, 4) the camera's pose as the robot knows it: its joint encoders through its kinematics (with
        the mount it is told), not the simulator's truth."""
        return vr.camera_pose(self.robot, vc.joint_positions(self.cell))[None]

    def measure(self, needs: frozenset[str]) -> tuple[Measurement, Array]:
        """Render, track, and the features for the law (NaN and incomplete when lost)."""
        t0 = time.perf_counter()
        self._poses.append(vc.camera_pose(self.cell))
        self.image = self.camera.frame()
        t1 = time.perf_counter()
        self.vision = self.tracker.track(self.image)
        features = self._usable(self.vision)
        complete = features is not None
        if features is None:
            features = self.vision.features
        measurement = vision_measurement(self.cell, self.tracker.K, features, self.vision.spot_px,
                                         needs if complete else frozenset())
        t2 = time.perf_counter()
        self.timing["render"].append(self.camera.renderer.last_draw_ms)
        self.timing["frame"].append((t1 - t0) * 1e3)
        for step, ms in self.camera.formation_ms.items():
            self.timing.setdefault(f"formation_{step}", []).append(ms)
        self.timing["vision"].append((t2 - t1) * 1e3)
        if complete:
            self._previous = (features.u, np.zeros(6))
        return measurement, np.array([complete])

    def apply(self, screw: Array, dt: float) -> tuple[Array, tuple[str, ...]]:
        """Joint velocities for the camera screw (1, 6) by damped least squares, then ``dt`` of physics."""
        t0 = time.perf_counter()
        solution = vr.screw_to_qdot(self.robot, vc.joint_positions(self.cell), screw[0])
        t1 = time.perf_counter()
        vc.apply_joint_velocity(self.cell, solution.qdot, dt)
        self.timing["robot"].append((t1 - t0) * 1e3)
        self.timing["physics"].append((time.perf_counter() - t1) * 1e3)
        if self._previous is not None:
            self._previous = (self._previous[0], screw[0])
        return np.array([solution.scale]), solution.reasons

    def why_lost(self, run: int) -> str:
        """What the vision misses and, when the arm's own body hides the trihedron (ground truth), that too."""
        message = (self.vision.message if self.vision is not None else "") or _orientation_failure(self.vision)
        self.self_occlusion = vc.arm_occlusion(self.cell).describe()
        return f"{message}; self-occlusion: {self.self_occlusion}" if self.self_occlusion else message

    def _usable(self, result: VisionResult) -> LineFeatures | None:
        """The frame's features for the law, or None when the edges are lost; u̲_i predicted by eq (20) from the
        previous cycle where §4.4 is singular."""
        if not result.ok:
            return None
        features = result.features
        if np.isnan(features.laser):
            self.laser_missing += 1
        if np.all(np.isfinite(features.u)):
            self.held = 0
            return features
        if self._previous is None:
            self.held = self.config.max_orientation_hold + 1
            return None
        self.held, self.held_total = self.held + 1, self.held_total + 1
        if self.held > self.config.max_orientation_hold:
            return None
        u = propagate_directions(self._previous[0], self._previous[1], self.config.dt)
        return LineFeatures(features.h, u, features.junction, features.laser)
