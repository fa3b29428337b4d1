"""The replay plant's runner (the registry's ``runner`` for ``replay``; ``vs-lines track SOURCE``): open the
recorded frames, teach from the taught frame, run the vision and the law on every frame
(:mod:`vs_lines.plants.replay`), and keep what it found: one results line per frame (appended and flushed as it
goes, so an interrupted replay keeps the frames done), the summary, the recording.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vs_lines.config.scenario import Scenario
from vs_lines.control.laws import law_spec
from vs_lines.errors import ReplayError
from vs_lines.interrupt import signals_deferred
from vs_lines.io.progress import SERVOING
from vs_lines.io.results import ResultsFile
from vs_lines.loop.run import Frames, RunOutcome, RunRequest, phases
from vs_lines.loop.setups import replay_settings
from vs_lines.plants.replay import (
    FrameOutcome,
    Replay,
    camera_of,
    replay_frames,
    track_summary,
)
from vs_lines.plants.replay_sources import Frame, Source, open_source
from vs_lines.record.viewing import Viewing
from vs_lines.vision.decode import read_image

#: Results lines are flushed to disk every this many frames (and at the end, however it ends).
FLUSH_EVERY = 25


def taught_image(frames: Frames, source: Source) -> tuple[np.ndarray, Source]:
    """The taught frame: ``--taught``, else the one a vs-lines recording carries, else the source's first frame
    (which is then still replayed as frame 0)."""
    if frames.taught is not None:
        image = read_image(frames.taught)
        if image is None:
            raise ReplayError(f"--taught {frames.taught}: not an image OpenCV can read")
        return image, source
    if source.taught_image is not None:
        return source.taught_image, source
    first = next(source.frames, None)
    if first is None or first.image is None:
        raise ReplayError(f"{source.path}: its first frame cannot be read, and a taught frame is needed: give "
                          "--taught IMAGE")

    rest = source.frames

    def again() -> Any:
        yield first
        yield from rest

    source.frames = again()
    return first.image, source


def run(scenario: Scenario, request: RunRequest) -> RunOutcome:
    """Replay ``request.frames`` with ``scenario``'s part, camera and law; the summary's status is ``tracked``,
    ``lost_features`` or ``interrupted``; the outcome's result is the ``Replay``. The results lines and the
    recording are written as it goes."""
    frames = request.frames
    if frames is None:
        raise ReplayError("the replay plant runs on recorded frames: give a SOURCE (vs-lines track SOURCE)")
    source = open_source(frames.source, frames.topic)
    image, source = taught_image(frames, source)
    settings = replay_settings(scenario)
    camera = camera_of(settings.camera, frames.calibration, source)
    if image.shape[:2] != (camera.height, camera.width):
        raise ReplayError(f"the taught frame is {image.shape[1]}×{image.shape[0]}, the camera "
                          f"({camera.source}) {camera.width}×{camera.height}: give the camera's --calibration")
    law = law_spec(request.controller)
    replay = Replay(source, settings, law, camera, image)
    phases(request.on_phase)(SERVOING)
    status = _replay_all(replay, source, frames.results, request.record, request.progress)
    return RunOutcome(track_summary(replay, status, law.name), replay, settings, settings.T_part_desired)


def _replay_all(replay: Replay, source: Source, results_path: Path | None, record: Path | Viewing | None,
                progress: Callable[[int, int | None], None] | None) -> str:
    """Every frame through ``replay``, each results line flushed in batches, each frame recorded; the status."""
    recorder = None
    if record is not None:
        from vs_lines.plants.replay_recording import TrackRecorder  # rerun: only when recording

        recorder = TrackRecorder(record, replay)
    pending: list[dict[str, Any]] = []
    with _results(results_path) as results:

        def flush() -> None:
            with signals_deferred():  # written and forgotten together: a signal here neither loses nor repeats
                results.append(pending)
                pending.clear()

        def on_frame(outcome: FrameOutcome) -> None:
            pending.append(outcome.record)
            if recorder is not None:
                recorder(outcome)
            if results is not None and len(pending) >= FLUSH_EVERY:
                flush()
            if progress is not None:
                progress(outcome.record["frame"] + 1, source.count)

        try:
            return replay_frames(replay, _checked(source, replay.camera.width, replay.camera.height),
                                 replay.settings.dt, on_frame)
        finally:
            if results is not None:
                flush()
            if recorder is not None:
                recorder.close()


def _checked(source: Source, width: int, height: int) -> Any:
    """The source's frames, a frame of another size than the camera's unreadable (named)."""
    for frame in source.frames:
        if frame.image is not None and frame.image.shape[:2] != (height, width):
            yield Frame(frame.index, frame.time_s, None, f"a {frame.image.shape[1]}×{frame.image.shape[0]} frame, "
                        f"the camera is {width}×{height}", frame.truth)
        else:
            yield frame


def _results(path: Path | None) -> Any:
    """The results file, emptied first (a replay writes its frames afresh), or nothing."""
    return contextlib.nullcontext() if path is None else _FreshResults(path)


class _FreshResults(ResultsFile):
    def __enter__(self) -> _FreshResults:
        super().__enter__()
        self.clear()
        return self
