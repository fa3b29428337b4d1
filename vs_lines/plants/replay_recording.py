"""Record a replay (``vs-lines track --record``): each frame with the lines and spot the vision found, the
camera where the replay estimates it (part frame), the errors against the taught frame and the stated bounds.
The glue between :mod:`vs_lines.plants.replay` and :mod:`vs_lines.record`."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vs_lines.geometry.features import feature_errors
from vs_lines.plants.replay import FrameOutcome, Replay
from vs_lines.record import (
    close_recording,
    log_camera_path,
    log_cycle,
    log_desired_lines,
    log_scene,
    log_series_styles,
    open_recording,
    paths,
)
from vs_lines.record.viewing import Viewing
from vs_lines.vision.image import encode_jpeg
from vs_lines.vision.result import vision_segments

#: JPEG quality of the recorded frames.
JPEG_QUALITY = 80


class TrackRecorder:
    """Records every frame of a replay that the vision measured."""

    def __init__(self, path: Path | Viewing, replay: Replay) -> None:
        self.replay = replay
        from vs_lines.record.blueprint import replay_blueprint

        self.stream = open_recording(path, blueprint=replay_blueprint())
        log_series_styles(self.stream)
        lines, camera = replay.view.lines, replay.camera
        log_scene(self.stream, lines.starts, lines.ends, lines.faces, camera.K, camera.width, camera.height)
        taught = replay.taught.vision
        log_desired_lines(self.stream, vision_segments(taught.lines_px, taught.junction_px, taught.lengths_px))
        self.positions: list[np.ndarray] = []

    def __call__(self, outcome: FrameOutcome) -> None:
        """Log one frame (at its time, else its index × [run] dt)."""
        vision, record = outcome.vision, outcome.record
        if vision is None or outcome.T_part_camera is None:
            return
        t = record["time_s"] if record["time_s"] is not None else record["frame"] * self.replay.settings.dt
        errors = feature_errors(vision.features, self.replay.taught.features)
        values: dict[str, np.ndarray | float] = {paths.ORIENTATION_ERROR: errors.orientation,
                                                 paths.IMAGE_ERROR: errors.image, paths.LASER_ERROR: errors.laser_px}
        if record["screw"] is not None:
            values[paths.SCREW_V], values[paths.SCREW_OMEGA] = (np.array(record["screw"][:3]),
                                                               np.array(record["screw"][3:]))
        accuracy = record["accuracy"]
        if accuracy["translation_m"] is not None:
            values[paths.ACCURACY_TRANSLATION] = 1e3 * accuracy["translation_m"]
        if accuracy["rotation_deg"] is not None:
            values[paths.ACCURACY_ROTATION] = accuracy["rotation_deg"]
        image = self.replay.last_image
        self.positions.append(outcome.T_part_camera[:3, 3])
        log_cycle(self.stream, float(t), outcome.T_part_camera,
                  encode_jpeg(image, JPEG_QUALITY) if image is not None else None,
                  vision_segments(vision.lines_px, vision.junction_px, vision.lengths_px), vision.junction_px,
                  vision.spot_px, np.full((2, 3), np.nan), values)

    def close(self) -> None:
        """Write the estimated camera path and close the recording."""
        if self.positions:
            log_camera_path(self.stream, np.array(self.positions))
        close_recording(self.stream)
