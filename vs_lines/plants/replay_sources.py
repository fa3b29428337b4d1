"""Recorded frames for the replay plant: a folder of images, a video file, a vs-lines rerun recording (``.rrd``)
or a ROS 2 bag's image topic, each read frame by frame as RGB (H, W, 3) uint8.

A frame that cannot be decoded is still a frame (``image`` None and ``problem`` in words): the replay reports
it ``unreadable_frame`` and goes on. A source that cannot be opened at all raises
:class:`~vs_lines.errors.ReplayError` (exit 2) naming the file and the fix. The readers are the libraries'
(OpenCV for images, PyAV for video, rerun's own reader for ``.rrd``, ``rosbags`` for bags), imported only when
their kind of source is read.

A vs-lines recording carries what teaching found (:data:`TEACHING_RECORD`, JSON written by the cell's recorder):
the intrinsics, the learned laser line and k, the part and the taught pose's truth; and the taught frame
(:data:`TEACHING_IMAGE`). Its frames' times are the run's ``sim_time``, and their camera poses (``world/camera``,
the simulator's truth) are kept for reports only.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vs_lines.errors import ReplayError
from vs_lines.record import paths
from vs_lines.record.reader import read_recording
from vs_lines.vision.decode import bag_image, decode, read_image

#: Image files a folder source reads (by suffix, case-insensitive), in the order of their names.
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".webp")
#: Video files (read with PyAV).
VIDEO_SUFFIXES = (".mp4", ".avi", ".mkv", ".mov", ".webm", ".m4v", ".mpg", ".mpeg")
#: ROS 2 bag storage files (a bag is also a folder with ``metadata.yaml``).
BAG_SUFFIXES = (".db3", ".mcap")
#: The sensor_msgs types a bag's image topic may have.
IMAGE_MSGTYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")
#: Entity paths of what teaching found and of the taught frame, in a vs-lines recording.
TEACHING_RECORD = paths.TEACHING_RECORD
TEACHING_IMAGE = paths.TEACHING_IMAGE


@dataclass(frozen=True)
class Frame:
    """One recorded frame: its index in the source (from 0), its time [s] (None: the source has none), the
    image (RGB (H, W, 3) uint8; None when it could not be decoded, ``problem`` then says why) and, for a vs-lines
    recording, the camera's true pose T_part_camera (4, 4) (None elsewhere; for reports only)."""

    index: int
    time_s: float | None
    image: np.ndarray | None
    problem: str = ""
    truth: np.ndarray | None = None


@dataclass
class Source:
    """A replay source: its frames (an iterator, read once) and what it carries itself."""

    path: Path
    kind: str  #: "images", "video", "rrd" or "bag"
    frames: Iterator[Frame]
    count: int | None = None  #: the frames it holds, where known before reading them
    taught_image: np.ndarray | None = None  #: the taught frame a vs-lines recording carries
    teaching: dict[str, Any] = field(default_factory=dict)  #: what teaching found (a vs-lines recording)


def open_source(path: str | Path, topic: str | None = None) -> Source:
    """The replay source at ``path``: a folder of images, a ROS 2 bag (a folder with ``metadata.yaml``, or its
    ``.db3``/``.mcap`` file; ``topic`` picks the image topic when it has several), a video file or a vs-lines
    ``.rrd``. ReplayError naming the path when it is none of those or cannot be opened."""
    path = Path(path)
    if not path.exists():
        raise ReplayError(f"{path}: no such file or folder (give a folder of images, a video, a .rrd or a ROS 2 bag)")
    suffix = path.suffix.lower()
    if (path.is_dir() and (path / "metadata.yaml").exists()) or suffix in BAG_SUFFIXES:
        return _bag(path, topic)
    if topic is not None:
        raise ReplayError(f"--topic {topic}: only a ROS 2 bag has topics, {path} is not one")
    if path.is_dir():
        return _folder(path)
    if suffix == ".rrd":
        return _recording(path)
    if suffix in VIDEO_SUFFIXES:
        return _video(path)
    raise ReplayError(f"{path}: not a source the replay reads (a folder of {'/'.join(IMAGE_SUFFIXES)} images, a "
                      f"video {'/'.join(VIDEO_SUFFIXES)}, a vs-lines .rrd, or a ROS 2 bag)")


def _folder(path: Path) -> Source:
    files = sorted(p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file())
    if not files:
        raise ReplayError(f"{path}: no image files ({', '.join(IMAGE_SUFFIXES)}) in this folder")

    def frames() -> Iterator[Frame]:
        for index, file in enumerate(files):
            image = read_image(file)
            yield Frame(index, None, image, "" if image is not None else f"{file.name} cannot be decoded")

    return Source(path, "images", frames(), len(files))


def _video(path: Path) -> Source:
    try:
        import av
    except ImportError:  # pragma: no cover - a declared dependency of the replay
        raise ReplayError('reading a video needs PyAV: pip install "vs-lines[replay]"') from None
    try:
        container = av.open(str(path))
        stream = container.streams.video[0]
    except (av.error.FFmpegError, IndexError, OSError) as exc:
        raise ReplayError(f"{path}: not a video PyAV can read ({exc})") from None
    count = stream.frames or None

    def frames() -> Iterator[Frame]:
        index = 0
        try:
            for decoded in container.decode(stream):
                time = float(decoded.time) if decoded.time is not None else None
                yield Frame(index, time, np.ascontiguousarray(decoded.to_ndarray(format="rgb24")))
                index += 1
        except av.error.FFmpegError as exc:  # a damaged stream: what was decoded stands, the rest is one loss
            yield Frame(index, None, None, f"the video cannot be decoded past frame {index} ({exc})")
        finally:
            container.close()

    return Source(path, "video", frames(), count)


def _recording(path: Path) -> Source:
    """A vs-lines ``.rrd``: its camera frames by ``sim_time``, the true poses logged with them, the taught frame
    and what teaching found."""
    recorded = read_recording(path)
    if not recorded.images:
        raise ReplayError(f"{path}: a rerun recording without camera frames at {paths.IMAGE} (record a run with "
                          "`vs-lines run --record`)")
    times = sorted(recorded.images)

    def frames() -> Iterator[Frame]:
        for index, time in enumerate(times):
            image = decode(recorded.images[time])
            yield Frame(index, time, image, "" if image is not None else f"the frame at {time:.3f} s cannot be "
                        "decoded", recorded.poses.get(time))

    taught = decode(recorded.taught_image) if recorded.taught_image is not None else None
    return Source(path, "rrd", frames(), len(times), taught, recorded.teaching)


def _bag(path: Path, topic: str | None) -> Source:
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:  # pragma: no cover - a declared dependency of the replay
        raise ReplayError('reading a ROS 2 bag needs rosbags: pip install "vs-lines[replay]"') from None

    bag = path.parent if path.suffix.lower() in BAG_SUFFIXES and (path.parent / "metadata.yaml").exists() else path
    try:
        reader = AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except Exception as exc:  # rosbags raises its own types for an unreadable bag
        raise ReplayError(f"{path}: not a ROS 2 bag rosbags can read ({exc})") from None
    topics = sorted({c.topic for c in reader.connections if c.msgtype in IMAGE_MSGTYPES})
    if topic is None and len(topics) != 1:
        reader.close()
        which = f"it has {', '.join(topics)}" if topics else "it has no sensor_msgs Image or CompressedImage topic"
        raise ReplayError(f"{path}: pick the image topic with --topic ({which})")
    topic = topic or topics[0]
    if topic not in topics:
        reader.close()
        raise ReplayError(f"--topic {topic}: not an image topic of {path} (its image topics: "
                          f"{', '.join(topics) or 'none'})")
    connections = [c for c in reader.connections if c.topic == topic]
    count = sum(c.msgcount for c in connections)

    def frames() -> Iterator[Frame]:
        try:
            for index, (connection, stamp, raw) in enumerate(reader.messages(connections=connections)):
                try:
                    message = reader.deserialize(raw, connection.msgtype)
                    image, problem = bag_image(message, connection.msgtype)
                except Exception as exc:  # a damaged message is one unreadable frame, not the end
                    image, problem = None, f"message {index} cannot be read ({exc})"
                yield Frame(index, stamp * 1e-9, image, problem)
        finally:
            reader.close()

    return Source(path, "bag", frames(), count)
