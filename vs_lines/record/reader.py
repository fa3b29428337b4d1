"""Read a vs-lines recording (``.rrd``) back: its camera frames by time, the camera's logged poses, the taught
frame and what teaching found (:data:`~vs_lines.record.paths.TEACHING_RECORD`). The replay plant's ``.rrd``
source; rerun's own reader (``rerun.chunk.RrdReader``), columns matched by their component's field name so
that the reader holds across rerun's releases."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vs_lines.errors import ReplayError
from vs_lines.record import paths


@dataclass
class Recorded:
    """What a vs-lines recording holds for a replay.

    Attributes:
        images: encoded camera frames by ``sim_time`` [s].
        poses: T_part_camera (4, 4) logged at ``world/camera`` by ``sim_time`` [s] (the simulator's truth).
        taught_image: the encoded taught frame, or None.
        teaching: what teaching found (empty for a recording that does not carry it).
        series: the plotted values by entity path (``plots/...``), each by ``sim_time`` [s] (e.g. the law's
            Ω and V of every cycle, :data:`~vs_lines.record.paths.ROTATION_CONTROL`).
    """

    images: dict[float, bytes] = field(default_factory=dict)
    poses: dict[float, np.ndarray] = field(default_factory=dict)
    taught_image: bytes | None = None
    teaching: dict[str, Any] = field(default_factory=dict)
    series: dict[str, dict[float, np.ndarray]] = field(default_factory=dict)


def read_recording(path: Path) -> Recorded:
    """The frames, poses and teaching of the recording at ``path``; ReplayError when rerun cannot read it."""
    import rerun.chunk as rc

    try:
        chunks = list(rc.RrdReader(str(path)).stream())
    except Exception as exc:  # rerun raises its own types for a file that is not a recording
        raise ReplayError(f"{path}: not a rerun recording rerun can read ({exc})") from None
    recorded = Recorded()
    for chunk in chunks:
        entity = chunk.entity_path.lstrip("/")
        batch = chunk.to_record_batch()
        columns = {name.rsplit(":", 1)[-1]: batch.column(name).to_pylist() for name in batch.schema.names
                   if ":" in name}
        timed = paths.TIMELINE in batch.schema.names
        times = _seconds(batch.column(paths.TIMELINE)) if timed else []
        if entity == paths.TEACHING_RECORD and "text" in columns:
            recorded.teaching = json.loads(columns["text"][-1][0])
        elif entity == paths.TEACHING_IMAGE and "blob" in columns:
            recorded.taught_image = bytes(columns["blob"][-1][0])
        elif entity == paths.IMAGE and "blob" in columns and timed:
            recorded.images.update((t, bytes(blob[0])) for t, blob in zip(times, columns["blob"], strict=True)
                                   if blob)
        elif entity.startswith("plots/") and "scalars" in columns and timed:
            values = recorded.series.setdefault(entity, {})
            values.update((t, np.asarray(v, dtype=float)) for t, v in zip(times, columns["scalars"], strict=True)
                          if v is not None)
        elif entity == paths.CAMERA and "translation" in columns and "mat3x3" in columns and timed:
            for t, translation, matrix in zip(times, columns["translation"], columns["mat3x3"], strict=True):
                if translation and matrix:
                    recorded.poses[t] = _pose(translation[0], matrix[0])
    return recorded


def _pose(translation: Any, matrix: Any) -> np.ndarray:
    """T (4, 4) from a Transform3D's translation and its 3 × 3 matrix (rerun stores it column-major)."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(matrix, dtype=float).reshape(3, 3).T
    T[:3, 3] = np.asarray(translation, dtype=float)
    return T


def _seconds(column: Any) -> list[float]:
    """A rerun duration column → seconds."""
    import pyarrow as pa

    return [float(v) * 1e-9 for v in column.cast(pa.int64()).to_pylist()]
