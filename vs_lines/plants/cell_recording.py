"""Record the closed loop in the cell cycle by cycle (rerun .rrd): the glue between the loop's steps and
:mod:`vs_lines.record`. Kept apart from the kinematic recording, which needs neither MuJoCo nor the vision."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vs_lines import cell as vc
from vs_lines.cell.arm_view import arm_geoms, body_poses
from vs_lines.geometry.se3 import inverse, transform_points
from vs_lines.geometry.vectors import Array
from vs_lines.model.part import orthogonal_trihedron
from vs_lines.plants.cell_run import CellSession, CellStep, CellTeaching
from vs_lines.record import (
    close_recording,
    log_camera_path,
    log_cycle,
    log_desired_lines,
    log_scene,
    log_series_styles,
    log_teaching,
    open_recording,
    paths,
)
from vs_lines.record.arm import log_arm, log_arm_pose
from vs_lines.record.viewing import Viewing
from vs_lines.vision.image import encode_jpeg
from vs_lines.vision.result import vision_segments

#: The teaching record's format (a replay refuses another).
TEACHING_FORMAT = "vs-lines teaching 1"


def teaching_record(session: CellSession, teaching: CellTeaching, T_part_world: Array) -> dict[str, object]:
    """What teaching found, as the recording keeps it for a replay (:mod:`vs_lines.plants.replay`): the camera as
    the vision knows it (K, distortion, size), the learned laser line and k (eq 51), the laser's mount, the part,
    the noise floor (the schedule's latches come from it), and the taught pose's truth (T_part_camera, for
    reports only)."""
    config, tracker = session.cell.config, session.tracker
    distortion = tracker.lens.coefficients.tolist() if tracker.lens is not None else [0.0] * 5
    return {
        "format": TEACHING_FORMAT,
        "camera": {"K": tracker.K.tolist(), "distortion": distortion, "width": config.camera.width,
                   "height": config.camera.height},
        "laser_line": {"origin_px": np.asarray(teaching.laser_line.origin, dtype=float).tolist(),
                       "direction": np.asarray(teaching.laser_line.direction, dtype=float).tolist()},
        "k_px_per_m": float(teaching.k),
        "laser": {"baseline_m": config.laser.baseline_m, "tilt_deg": config.laser.tilt_deg},
        "part": {"plate_size_m": config.part.plate_size},
        "noise_floor": teaching.floor.as_dict(),
        "taught_T_part_camera": (T_part_world @ teaching.T_world_camera).tolist(),
    }


class CellRecorder:
    """Records every cycle of a closed loop in the cell (``on_step`` of :func:`vs_lines.plants.cell_run.servo`):
    the JPEG image, the detected and taught lines, the junction, the spot, the beam, the arm, the paper's
    plots."""

    def __init__(self, path: Path | Viewing, session: CellSession, teaching: CellTeaching,
                 jpeg_quality: int = 80) -> None:
        self.session, self.quality = session, jpeg_quality
        self.T_part_world = inverse(session.cell.config.part.T_world_part)
        self.stream = open_recording(path)
        lines = orthogonal_trihedron(session.cell.config.part.plate_size)
        K, config = vc.camera_intrinsics(session.cell), session.cell.config.camera
        log_scene(self.stream, lines.starts, lines.ends, lines.faces, K, config.width, config.height)
        log_series_styles(self.stream)
        taught = teaching.vision
        log_desired_lines(self.stream, vision_segments(taught.lines_px, taught.junction_px, taught.lengths_px))
        log_teaching(self.stream, teaching_record(session, teaching, self.T_part_world),
                     encode_jpeg(teaching.image, jpeg_quality) if teaching.image is not None else None)
        geoms = arm_geoms(session.cell)
        log_arm(self.stream, geoms)
        self.bodies = np.unique([geom.body for geom in geoms])
        self.positions: list[Array] = []

    def __call__(self, step: CellStep) -> None:
        """Log one cycle."""
        T = self.T_part_world @ step.T_world_camera
        self.positions.append(T[:3, 3])
        origin, _ = vc.laser_ray_world(self.session.cell)
        hit = vc.cast_laser(self.session.cell)
        beam = np.stack([origin, hit.point if hit is not None else np.full(3, np.nan)])
        vision, command, errors = step.vision, step.command, step.errors
        values: dict[str, Array | float] = {
            paths.ORIENTATION_ERROR: errors.orientation, paths.IMAGE_ERROR: errors.image,
            paths.LASER_ERROR: errors.laser_px, paths.LYAPUNOV_U: errors.lyapunov_u,
            paths.LYAPUNOV_H: errors.lyapunov_h,
        }
        if command is not None:
            values[paths.ROTATION_CONTROL] = command.Omega
            values[paths.TRANSLATION_CONTROL] = command.V_h + command.V_l
        log_cycle(self.stream, step.time, T, encode_jpeg(step.image, self.quality),
                  vision_segments(vision.lines_px, vision.junction_px, vision.lengths_px), vision.junction_px,
                  vision.spot_px, transform_points(self.T_part_world, beam), values)
        log_arm_pose(self.stream, self.bodies, self.T_part_world @ body_poses(self.session.cell, self.bodies))

    def close(self) -> None:
        """Write the camera path and close the file."""
        if self.positions:
            log_camera_path(self.stream, np.array(self.positions))
        close_recording(self.stream)
