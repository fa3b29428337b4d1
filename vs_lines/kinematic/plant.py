"""The ideal-camera plant: B cameras moved by the commanded screws, integrated exactly on SE(3), observing a
rigid line set with exact features (or features re-measured from perturbed pixels, :mod:`.perturb`).

It is one of the loop's plants (``vs_lines.loop.loop``): ``measure`` gives the features of every run,
``apply`` moves every camera by its screw for one period (a zero-order hold: T ← T · exp(ξ dt)).
"""

from __future__ import annotations

import time

import numpy as np

from vs_lines.control.measurement import Measurement
from vs_lines.control.pbvs import estimate_pose
from vs_lines.geometry.camera import project, view_line
from vs_lines.geometry.laser import LaserLine
from vs_lines.geometry.se3 import se3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.observe import Observation, observe
from vs_lines.kinematic.perturb import Measurer, Perturbation, adjoint
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.model.part import LineSet


def measurement_of(obs: Observation, needs: frozenset[str], camera: IdealCamera, laser: LaserPointer) -> Measurement:
    """The loop's measurement of an observation: point IBVS's points and the (ρ, θ) lines' depths are the
    simulator's true ones; PBVS's pose is estimated from the edges, the junction and the calibrated laser."""
    f = obs.features
    batch = f.h.shape[:-2]
    pose = np.full(batch + (4, 4), np.nan)
    if "pose" in needs and f.n_lines == 3:  # the trihedron's pose (§4.4 edges, laser depth)
        spot_ray = view_line(np.linalg.inv(camera.K), obs.spot_px)
        pose = estimate_pose(f.u, f.junction, spot_ray, laser.origin, laser.direction)
    return Measurement(f, obs.spot_px, obs.points_xy, obs.points_depth, obs.depth, pose)


class KinematicPlant:
    """B ideal cameras at ``T_part_camera`` (B, 4, 4), measured through ``perturbation`` (seeded).

    Attributes:
        T: (B, 4, 4) the current camera poses in the part frame [m].
        path_length_m: (B,) length of each camera centre's path so far [m].
        min_plane_distance_m: (B,) closest approach of each camera centre to a plane of the part frame [m]
            (the trihedron's singular views, §3.4).
        max_junction_offset_px: (B,) farthest the junction's image went from the image centre [px].
    """

    def __init__(self, T_part_camera: Array, lines: LineSet, camera: IdealCamera, laser: LaserPointer | None,
                 laser_line: LaserLine | None, perturbation: Perturbation, seed: int) -> None:
        self.T = np.array(T_part_camera, dtype=float).reshape(-1, 4, 4)
        self.batch = len(self.T)
        self.lines, self.camera, self.laser = lines, camera, laser or LaserPointer()
        self.laser_line = laser_line
        self.measurer = Measurer(perturbation, camera.K, laser_line, self.batch, seed)
        self._command_to_camera = adjoint(perturbation.T_camera_command()).T  # hand-eye: the camera moves as Ad ξ
        #: the cameras' poses as the commands put them (the robot's own knowledge, blind to hand-eye errors)
        self._commanded = self.T.copy()
        self.latency = perturbation.latency_steps  #: cycles from a pose to the measurement of it
        self.path_length_m = np.zeros(self.batch)
        self.min_plane_distance_m = np.abs(self.T[:, :3, 3]).min(-1)
        self.max_junction_offset_px = np.zeros(self.batch)
        self.timing: dict[str, list[float]] = {"vision": [], "physics": []}
        self._centre = camera.K[:2, 2]
        self._lost: Array = np.zeros(self.batch, dtype=bool)

    def observe(self) -> Observation:
        """The ideal observation of the current poses (ground truth, for reports)."""
        return observe(self.T, self.lines, self.camera, self.laser, self.laser_line)

    def measure(self, needs: frozenset[str]) -> tuple[Measurement, Array]:
        """The features each run's controller gets this cycle, and which runs see every line and the junction."""
        t0 = time.perf_counter()
        obs = self.measurer(self.observe())
        with np.errstate(invalid="ignore", divide="ignore"):  # the junction's view line projects to its pixel
            junction_px = project(self.camera.K, obs.features.junction)
        self.max_junction_offset_px = np.fmax(self.max_junction_offset_px,
                                              np.linalg.norm(junction_px - self._centre, axis=-1))
        complete = obs.features.lines_finite() & obs.in_view
        self._lost = ~complete
        measurement = measurement_of(obs, needs, self.camera, self.laser)
        self.timing["vision"].append((time.perf_counter() - t0) * 1e3)
        return measurement, complete

    def apply(self, screw: Array, dt: float) -> tuple[Array, tuple[str, ...]]:
        """Move every camera by its screw (B, 6) for ``dt`` [s]; an ideal camera follows it all (scale 1)."""
        t0 = time.perf_counter()
        T_next = self.T @ se3_exp(screw @ self._command_to_camera * dt)
        self._commanded = self._commanded @ se3_exp(screw * dt)
        self.path_length_m += np.linalg.norm(T_next[:, :3, 3] - self.T[:, :3, 3], axis=-1)
        self.T = T_next
        self.min_plane_distance_m = np.minimum(self.min_plane_distance_m, np.abs(self.T[:, :3, 3]).min(-1))
        self.timing["physics"].append((time.perf_counter() - t0) * 1e3)
        return np.ones(self.batch), ()

    def odometry(self) -> Array:
        """(B, 4, 4) the cameras' poses as the commanded screws put them (:func:`vs_lines.loop.loop.odometry`)."""
        return self._commanded

    def why_lost(self, run: int) -> str:
        """Which features run ``run`` lost, in words."""
        obs = self.observe()
        missing = [f"line {i}" for i in np.flatnonzero(~obs.lines_in_view[run])]
        if not missing:
            return "the junction left the image" if self.lines.junction is not None else "a line left the image"
        return f"{', '.join(missing)} out of view or unmeasurable"
