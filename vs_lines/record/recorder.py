"""Every rerun call of vs-lines: open a recording, log the static scene, log a whole trajectory (columnar) or
one servo cycle. Inputs are plain arrays in the frames of :mod:`vs_lines.record.paths`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr

from vs_lines.errors import VsLinesError
from vs_lines.geometry.vectors import Array
from vs_lines.record import paths
from vs_lines.record.blueprint import servo_blueprint


def open_recording(path: Path, application_id: str = "vs-lines") -> rr.RecordingStream:
    """A recording stream saving to ``path`` (.rrd), with the vs-lines blueprint."""
    path = Path(path)
    if path.suffix != ".rrd":
        raise VsLinesError(f"--record {path}: a rerun recording file must end in .rrd")
    stream = rr.RecordingStream(application_id)
    stream.save(str(path))
    stream.send_blueprint(servo_blueprint())
    return stream


def log_scene(stream: rr.RecordingStream, starts: Array, ends: Array, faces: Array, K: Array, width: int,
              height: int) -> None:
    """The static part (faces as a mesh, the observed lines) and the camera model (pinhole, RDF axes)."""
    if len(faces):
        corner, a, b = faces[:, 0], faces[:, 1], faces[:, 2]
        vertices = np.stack([corner, corner + a, corner + a + b, corner + b], axis=1).reshape(-1, 3)
        quads = 4 * np.arange(len(faces))[:, None]
        triangles = np.concatenate([quads + [0, 1, 2], quads + [0, 2, 3]])
        stream.log(paths.PLATES, rr.Mesh3D(vertex_positions=vertices, triangle_indices=triangles,
                                           albedo_factor=[0.75, 0.75, 0.78, 0.6]), static=True)
    stream.log(paths.EDGES, rr.LineStrips3D(np.stack([starts, ends], axis=1), colors=_edge_colors(len(starts)),
                                            radii=0.004), static=True)
    stream.log(paths.IMAGE, rr.Pinhole(image_from_camera=K, resolution=[width, height],
                                       camera_xyz=rr.ViewCoordinates.RDF, image_plane_distance=0.1), static=True)


def log_desired_lines(stream: rr.RecordingStream, segments_px: Array) -> None:
    """The taught image lines (n, 2, 2) [px], static, dashed grey."""
    stream.log(paths.DESIRED_LINES, rr.LineStrips2D(segments_px, colors=[200, 200, 200], radii=1.0), static=True)


def log_trajectory(
    stream: rr.RecordingStream,
    times: Array,
    T_part_camera: Array,
    segments_px: Array,
    junction_px: Array,
    spot_px: Array,
    beam: Array,
    series: dict[str, Array],
) -> None:
    """A whole run at once (columnar), S samples.

    Args:
        times: (S,) [s]; T_part_camera: (S, 4, 4); segments_px: (S, n, 2, 2) the lines in the image;
        junction_px, spot_px: (S, 2) [px] (NaN: not seen); beam: (S, 2, 3) laser origin and spot, part frame;
        series: time series by entity path (``paths.ROTATION_CONTROL`` ...), each (S,) or (S, k).
    """
    index = [rr.TimeColumn(paths.TIMELINE, duration=times)]
    stream.send_columns(paths.CAMERA, indexes=index, columns=rr.Transform3D.columns(
        translation=T_part_camera[:, :3, 3], mat3x3=T_part_camera[:, :3, :3]))
    for path, values in series.items():
        stream.send_columns(path, indexes=index, columns=rr.Scalars.columns(scalars=values))
    log_camera_path(stream, T_part_camera[:, :3, 3])
    colors = _edge_colors(segments_px.shape[1])
    for i, t in enumerate(times):
        stream.set_time(paths.TIMELINE, duration=float(t))
        stream.log(paths.IMAGE_LINES, rr.LineStrips2D(segments_px[i], colors=colors, radii=1.5))
        stream.log(paths.JUNCTION, rr.Points2D([junction_px[i]], colors=[255, 255, 255], radii=4.0))
        stream.log(paths.LASER_SPOT, rr.Points2D([spot_px[i]], colors=[255, 30, 30], radii=4.0))
        stream.log(paths.LASER_BEAM, rr.LineStrips3D([beam[i]], colors=[255, 30, 30], radii=0.002))


def log_series_styles(stream: rr.RecordingStream) -> None:
    """Names and colours of the multi-component time series (x, y, z)."""
    for path in (paths.ROTATION_CONTROL, paths.TRANSLATION_CONTROL):
        stream.log(path, rr.SeriesLines(names=["x", "y", "z"], colors=paths.EDGE_COLORS), static=True)


def _edge_colors(n: int) -> list[list[int]]:
    return [paths.EDGE_COLORS[i % len(paths.EDGE_COLORS)] for i in range(n)]


def log_cycle(stream: rr.RecordingStream, t: float, T_part_camera: Array, jpeg: bytes | None, segments_px: Array,
              junction_px: Array, spot_px: Array, beam: Array, values: dict[str, Array | float]) -> None:
    """One servo cycle at sim time ``t`` [s]: camera pose, the image (JPEG), the lines seen (n, 2, 2) [px], the
    junction and spot (2,) [px], the laser beam (2, 3) in the part frame and the plotted values by path."""
    stream.set_time(paths.TIMELINE, duration=float(t))
    stream.log(paths.CAMERA, rr.Transform3D(translation=T_part_camera[:3, 3], mat3x3=T_part_camera[:3, :3]))
    if jpeg is not None:
        stream.log(paths.IMAGE, rr.EncodedImage(contents=jpeg, media_type="image/jpeg"))
    stream.log(paths.IMAGE_LINES, rr.LineStrips2D(segments_px, colors=_edge_colors(len(segments_px)), radii=1.5))
    stream.log(paths.JUNCTION, rr.Points2D([junction_px], colors=[255, 255, 255], radii=4.0))
    stream.log(paths.LASER_SPOT, rr.Points2D([spot_px], colors=[255, 30, 30], radii=4.0))
    stream.log(paths.LASER_BEAM, rr.LineStrips3D([beam], colors=[255, 30, 30], radii=0.002))
    for path, value in values.items():
        stream.log(path, rr.Scalars(np.atleast_1d(np.asarray(value, dtype=float))))


def log_camera_path(stream: rr.RecordingStream, positions: Array) -> None:
    """The camera trajectory (S, 3) [m], part frame, as one static strip."""
    stream.log(paths.CAMERA_PATH, rr.LineStrips3D([positions], colors=[250, 200, 40]), static=True)
