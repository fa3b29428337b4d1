"""The ideal-camera simulator: a camera moved by the commanded screw, integrated exactly on SE(3), observing a
rigid line set with exact features. Vectorised over a batch of independent runs (leading dimension B).

One step: observe → errors and stop conditions → schedule → law → T ← T · exp(ξ dt) (exact for a screw ξ held
constant over the step, a zero-order hold).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from vs_lines.control.activation import ScheduleConfig, activation_weights, initial_schedule, update_schedule
from vs_lines.control.gains import Gains
from vs_lines.control.law import plucker_law
from vs_lines.errors import ScenarioError
from vs_lines.geometry.camera import project
from vs_lines.geometry.features import FeatureErrors, feature_errors
from vs_lines.geometry.se3 import pose_error, se3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.controllers import CONTROLLERS, BaselineConfig, baseline_command
from vs_lines.kinematic.observe import observe
from vs_lines.kinematic.part import LineSet, orthogonal_trihedron
from vs_lines.kinematic.perturb import Measurer, Perturbation, adjoint
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.kinematic.teach import Teaching, teach

STATUSES = ("running", "converged", "max_steps", "lost_features", "diverged", "interrupted")


@dataclass(frozen=True)
class Tolerances:
    """Convergence thresholds on the measured errors: Σ‖u̲−u̲*‖, Σ‖h̲−h̲*‖ and |s − s*| [px], to hold for
    ``settle_steps`` consecutive cycles (more than one for noisy features, which dip below by chance)."""

    orientation: float = 1e-9
    image: float = 1e-9
    laser_px: float = 1e-6
    settle_steps: int = 1


@dataclass(frozen=True)
class KinematicSetup:
    """Everything a kinematic run needs besides the poses."""

    lines: LineSet = field(default_factory=orthogonal_trihedron)
    camera: IdealCamera = field(default_factory=IdealCamera)
    laser: LaserPointer | None = field(default_factory=LaserPointer)
    gains: Gains = field(default_factory=Gains)
    schedule: ScheduleConfig = field(default_factory=ScheduleConfig)
    translation_law: str = "trihedron"  #: "trihedron" (eq 49) or "depth_weighted" (eq 47, desired depths)
    controller: str = "plucker"  #: one of CONTROLLERS: the paper's law or a baseline
    perturbation: Perturbation = field(default_factory=Perturbation)  #: robustness conditions (none by default)
    seed: int = 0  #: seeds the perturbation's noise and drops
    baseline: BaselineConfig = field(default_factory=BaselineConfig)
    dt: float = 0.02  #: control period [s]
    max_steps: int = 5000
    tolerances: Tolerances = field(default_factory=Tolerances)

    def __post_init__(self) -> None:
        if self.translation_law not in ("trihedron", "depth_weighted"):
            raise ScenarioError(f"[control] translation_law = {self.translation_law!r}: choose trihedron or "
                                "depth_weighted")
        if not np.isfinite(self.dt) or self.dt <= 0:
            raise ScenarioError(f"[run] dt = {self.dt!r}: the control period must be > 0 [s]")
        if self.controller not in CONTROLLERS:
            raise ScenarioError(f"--controller {self.controller!r}: choose one of {', '.join(CONTROLLERS)}")
        if not isinstance(self.max_steps, int) or self.max_steps < 1:
            raise ScenarioError(f"[run] max_steps = {self.max_steps!r}: must be an integer ≥ 1")


class History(NamedTuple):
    """Per step (S + 1 samples for S steps) and per run (B); controls hold S + 1 rows, the last one zero."""

    time: Array  #: (S+1,) [s]
    T_part_camera: Array  #: (S+1, B, 4, 4)
    h: Array  #: (S+1, B, n, 3)
    u: Array  #: (S+1, B, n, 3)
    laser: Array  #: (S+1, B) s [px]
    spot_px: Array  #: (S+1, B, 2)
    errors: FeatureErrors  #: each (S+1, B)
    screw: Array  #: (S+1, B, 6) camera screw (v, ω) [m/s, rad/s]
    Omega: Array  #: (S+1, B, 3) eq (43)
    V_h: Array  #: (S+1, B, 3)
    V_l: Array  #: (S+1, B, 3)


class SimulationResult(NamedTuple):
    """Outcome per run (B): status, steps taken, final measured and ground-truth errors; timings [ms]."""

    status: Array  #: (B,) one of STATUSES (never "running")
    steps: Array  #: (B,) steps until the stop
    errors: FeatureErrors  #: final, each (B,)
    translation_error_m: Array  #: (B,) camera position against the desired pose
    rotation_error_rad: Array  #: (B,)
    lines_lost: Array  #: (B,) lines out of view or unmeasurable at the stop
    path_length_m: Array  #: (B,) length of the camera centre's path [m]
    min_plane_distance_m: Array  #: (B,) closest approach of the camera centre to a plane of the part frame [m]
                                 #: (the trihedron's singular views, §3.4)
    max_junction_offset_px: Array  #: (B,) farthest the junction's image went from the image centre [px]
    teaching: Teaching
    timing_ms: dict[str, float]  #: medians per step: vision (observe), control, physics (integration), cycle
    history: History | None


def simulate(
    setup: KinematicSetup,
    T_part_desired: Array,
    T_part_initial: Array,
    keep_history: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> SimulationResult:
    """Servo every initial pose (B, 4, 4) (or one, (4, 4)) to ``T_part_desired`` (4, 4) with the paper's law.

    The desired features, laser line and k are taught at the desired pose first (:func:`teach`).
    """
    T = np.array(T_part_initial, dtype=float).reshape(-1, 4, 4)
    batch = T.shape[0]
    teaching = teach(T_part_desired, setup.lines, setup.camera, setup.laser)
    use_laser = teaching.laser_line is not None
    laser = setup.laser or LaserPointer()
    measure = Measurer(setup.perturbation, setup.camera.K, teaching.laser_line, batch, setup.seed)
    if setup.perturbation.measures_from_pixels:  # the taught image is measured by the same imperfect camera
        taught = Measurer(setup.perturbation, setup.camera.K, teaching.laser_line, 1, setup.seed + 1)(
            observe(T_part_desired, setup.lines, setup.camera, laser, teaching.laser_line))
        teaching = teaching._replace(desired=taught.features, observation=taught)
    command_to_camera = adjoint(setup.perturbation.T_camera_command())
    depths = None
    if setup.translation_law == "depth_weighted":
        depths = observe(T_part_desired, setup.lines, setup.camera, laser, None).depth
    status = np.full(batch, "running", dtype=object)
    steps = np.zeros(batch, dtype=int)
    schedule = initial_schedule(setup.schedule, (batch,))
    rows: list[tuple] = []
    timing: dict[str, list[float]] = {"vision": [], "control": [], "physics": [], "cycle": []}
    zero = np.zeros((batch, 3))
    path_length = np.zeros(batch)
    settled = np.zeros(batch, dtype=int)  # consecutive cycles within the tolerances
    plane_distance = np.abs(T[:, :3, 3]).min(-1)
    offset = np.zeros(batch)
    centre = setup.camera.K[:2, 2]
    try:
        for i in range(setup.max_steps + 1):
            t0 = time.perf_counter()
            t = i * setup.dt
            obs = measure(observe(T, setup.lines, setup.camera, laser, teaching.laser_line))
            t1 = time.perf_counter()
            with np.errstate(invalid="ignore", divide="ignore"):  # the junction's view line projects to its pixel
                junction_px = project(setup.camera.K, obs.features.junction)
            offset = np.fmax(offset, np.linalg.norm(junction_px - centre, axis=-1))
            errors = feature_errors(obs.features, teaching.desired)
            running = status == "running"
            steps[running] = i  # control steps applied so far
            converged = (errors.orientation < setup.tolerances.orientation) & (errors.image < setup.tolerances.image)
            if use_laser:
                converged &= errors.laser_px < setup.tolerances.laser_px
            settled = np.where(converged, settled + 1, 0)
            converged = settled >= setup.tolerances.settle_steps
            _stop(status, running & ~obs.features.lines_finite(), "lost_features")
            _stop(status, running & ~obs.in_view, "lost_features")
            if setup.controller == "pbvs":  # its depth comes from the laser spot
                _stop(status, running & ~np.isfinite(obs.spot_px).all(-1), "lost_features")
            _stop(status, running & converged, "converged")
            running = status == "running"
            if i == setup.max_steps:
                _stop(status, running, "max_steps")
                running[:] = False
            screw = np.zeros((batch, 6))
            command = None
            if running.any():
                schedule = update_schedule(schedule, setup.schedule, t, errors.orientation, errors.image)
                w_h, w_l = activation_weights(schedule, setup.schedule, t)
                weights = (w_h, w_l if use_laser else 0.0)
                if setup.controller == "plucker":
                    command = plucker_law(obs.features, teaching.desired, setup.gains, teaching.k, weights, depths)
                else:
                    command = baseline_command(setup.controller, setup.baseline, obs, teaching.observation,
                                               setup.camera, setup.laser)
                screw = np.where(running[:, None], command.screw, 0.0)
                _stop(status, running & ~np.isfinite(screw).all(-1), "diverged")
                screw = np.where((status == "running")[:, None], screw, 0.0)
            t2 = time.perf_counter()
            if keep_history:
                rows.append(_row(T, obs, errors, screw, command, zero))
            if not running.any():
                break
            T_next = T @ se3_exp(screw @ command_to_camera.T * setup.dt)  # hand-eye: the camera moves as Ad ξ
            path_length += np.linalg.norm(T_next[:, :3, 3] - T[:, :3, 3], axis=-1)
            T = T_next
            plane_distance = np.minimum(plane_distance, np.abs(T[:, :3, 3]).min(-1))
            t3 = time.perf_counter()
            for key, seconds in zip(timing, (t1 - t0, t2 - t1, t3 - t2, t3 - t0), strict=True):
                timing[key].append(seconds * 1e3)
            if progress is not None:
                progress(i + 1, setup.max_steps)
    except KeyboardInterrupt:  # Ctrl-C: the runs still going end as interrupted, with what they reached
        _stop(status, status == "running", "interrupted")

    final_obs = observe(T, setup.lines, setup.camera, laser, teaching.laser_line)
    final = feature_errors(final_obs.features, teaching.desired)
    translation, rotation = pose_error(T, T_part_desired)
    history = _stack(rows, setup.dt) if keep_history else None
    medians = {key: float(np.median(values)) if values else 0.0 for key, values in timing.items()}
    lines_lost = (~final_obs.lines_in_view).sum(-1)
    return SimulationResult(status, steps, final, translation, rotation, lines_lost, path_length, plane_distance,
                            offset, teaching, medians, history)


def _stop(status: Array, mask: Array, reason: str) -> None:
    status[mask & (status == "running")] = reason


def _row(T: Array, obs, errors: FeatureErrors, screw: Array, command, zero: Array) -> tuple:
    parts = (command.Omega, command.V_h, command.V_l) if command is not None else (zero, zero, zero)
    return (T, obs.features.h, obs.features.u, obs.features.laser, obs.spot_px, errors, screw) + tuple(parts)


def _stack(rows: list[tuple], dt: float) -> History:
    T, h, u, laser, spot, errors, screw, Omega, V_h, V_l = (list(column) for column in zip(*rows, strict=True))
    stacked_errors = FeatureErrors(*(np.stack(values) for values in zip(*errors, strict=True)))
    return History(
        time=np.arange(len(rows)) * dt, T_part_camera=np.stack(T), h=np.stack(h), u=np.stack(u),
        laser=np.stack(laser), spot_px=np.stack(spot), errors=stacked_errors, screw=np.stack(screw),
        Omega=np.stack(Omega), V_h=np.stack(V_h), V_l=np.stack(V_l),
    )
