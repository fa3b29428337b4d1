"""Every rerun call of vs-lines: open a recording (to a file or a live viewer), log the static scene, log a whole
trajectory (columnar) or one servo cycle. Inputs are plain arrays in the frames of :mod:`vs_lines.record.paths`."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from vs_lines.errors import RecordingError, VsLinesError
from vs_lines.geometry.vectors import Array
from vs_lines.io.write import put_in_place, staged
from vs_lines.record import paths
from vs_lines.record.blueprint import servo_blueprint
from vs_lines.record.relay import StdoutRelay
from vs_lines.record.viewing import Viewing

WEB_PORT = 9090  #: rerun's default port of the web viewer
#: Streams served over gRPC (and their URLs): they live until :func:`keep_serving` ends.
_SERVED: list[tuple[rr.RecordingStream, str]] = []
#: Streams saved to a file: the temporary file rerun writes and the .rrd it becomes once complete (by id).
_STAGED: dict[int, tuple[Path, Path]] = {}
#: Streams sent to stdout (by id), through a relay that tells when the reader went away.
_STDOUT: dict[int, StdoutRelay] = {}


def open_recording(target: Path | Viewing, application_id: str = "vs-lines",
                   blueprint: rrb.Blueprint | None = None) -> rr.RecordingStream:
    """A recording stream to ``target`` (a .rrd path, or a :class:`Viewing`), with ``blueprint`` (default: the
    servo loop's)."""
    viewing = target if isinstance(target, Viewing) else Viewing("file", path=Path(target))
    stream = rr.RecordingStream(application_id)
    _connect(stream, viewing)
    stream.send_blueprint(blueprint or servo_blueprint())
    return stream


def _connect(stream: rr.RecordingStream, viewing: Viewing) -> None:
    """Point ``stream`` at its destination, as ``rr.script_setup`` does for each of rerun's options."""
    if viewing.mode == "file":  # to a temporary file: a failed recording leaves no partial .rrd
        temporary, target = staged(Path(str(viewing.path)))
        try:
            stream.save(str(temporary))
        except RuntimeError as error:  # rerun writes the file's header at once: a full disk fails here
            if temporary != target:
                temporary.unlink(missing_ok=True)
            raise RecordingError(f"{target}: the recording could not be written: {error}") from None
        _STAGED[id(stream)] = (temporary, target)
    elif viewing.mode == "spawn":
        stream.spawn()
    elif viewing.mode == "connect":
        stream.connect_grpc(viewing.url)
    elif viewing.mode == "stdout":
        _STDOUT[id(stream)] = StdoutRelay()
        stream.stdout()
    else:
        url = stream.serve_grpc(grpc_port=viewing.grpc_port)
        rr.serve_web_viewer(web_port=viewing.web_port, open_browser=viewing.open_browser, connect_to=url)
        web = f"http://localhost:{viewing.web_port or WEB_PORT}/?url={url}"
        _SERVED.append((stream, f"{url} (open {web} in a browser, or run: rerun --connect {url})"))


def close_recording(stream: rr.RecordingStream) -> None:
    """Flush ``stream`` and close it, unless it is served: a served stream stays up for :func:`keep_serving`.

    A file is complete only then: it is moved from its temporary name onto its .rrd.

    Raises:
        VsLinesError: the data could not be delivered (a viewer that went away).
        RecordingError: the file could not be written (a full disk): no partial .rrd is left.
    """
    temporary, target = _STAGED.pop(id(stream), (None, None))
    relay = _STDOUT.pop(id(stream), None)
    if relay is not None:
        _close_stdout(stream, relay)
        return
    try:
        stream.flush()
    except RuntimeError as error:  # rerun reports an unreachable gRPC sink, or a failed file, so
        if temporary is not None and target is not None:
            stream.disconnect()
            if temporary != target:
                temporary.unlink(missing_ok=True)
            raise RecordingError(f"{target}: the recording could not be written: {error}") from None
        raise VsLinesError(f"the recording could not be delivered: {error}") from None
    if all(served is not stream for served, _ in _SERVED):
        stream.disconnect()
    if temporary is not None and target is not None:
        put_in_place(temporary, target)


def _close_stdout(stream: rr.RecordingStream, relay: StdoutRelay) -> None:
    """Flush a stream sent to stdout through its relay, and say whether it arrived."""
    try:
        stream.flush()
    finally:
        stream.disconnect()
        relay.close()
    if relay.reader_gone:
        closed = RecordingError("the recording streamed to stdout could not be delivered: its reader went away")
        closed.closed_pipe = True
        raise closed
    if relay.error is not None:
        raise RecordingError(f"stdout: the recording could not be written: {relay.error.strerror or relay.error}")


def keep_serving(notice: Callable[[str], None], sleep: Callable[[float], None] = time.sleep) -> None:
    """Keep the served recordings up until Ctrl-C (as ``rr.script_teardown``), then close them; ``notice``
    gets the line that says where to look."""
    if not _SERVED:
        return
    notice(f"serving the recording at {'; '.join(where for _, where in _SERVED)}; Ctrl-C to stop")
    try:
        while True:
            sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        while _SERVED:
            _SERVED.pop()[0].disconnect()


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


def log_teaching(stream: rr.RecordingStream, record: dict[str, object], taught_jpeg: bytes | None) -> None:
    """What teaching found (a JSON document a replay reads back: :mod:`vs_lines.record.reader`) and the taught
    frame (JPEG), static."""
    stream.log(paths.TEACHING_RECORD, rr.TextDocument(json.dumps(record), media_type="text/plain"), static=True)
    if taught_jpeg is not None:
        stream.log(paths.TEACHING_IMAGE, rr.EncodedImage(contents=taught_jpeg, media_type="image/jpeg"), static=True)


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
        times: (S,) [s].
        T_part_camera: (S, 4, 4) the camera's poses in the part frame.
        segments_px: (S, n, 2, 2) the lines in the image.
        junction_px: (S, 2) [px] (NaN: not seen).
        spot_px: (S, 2) [px] (NaN: not seen).
        beam: (S, 2, 3) laser origin and spot, part frame.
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
    """Names and colours of the time series: x, y, z of the screws, one colour per error."""
    for path in (paths.ROTATION_CONTROL, paths.TRANSLATION_CONTROL, paths.SCREW_V, paths.SCREW_OMEGA):
        stream.log(path, rr.SeriesLines(names=["x", "y", "z"], colors=paths.EDGE_COLORS), static=True)
    for path, (color, name) in paths.ERROR_STYLES.items():
        stream.log(path, rr.SeriesLines(names=[name], colors=[color]), static=True)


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
