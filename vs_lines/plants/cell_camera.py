"""The eye-in-hand camera of a cell: the renderer (wide where the lens distorts), the image formation of every
frame (:mod:`vs_lines.plants.cell_imaging`) and the frames in flight (latency).

Latency: a frame taken at cycle t reaches the vision at cycle t + ``latency_cycles``; the camera holds the
frames in flight in a FIFO. When the arm has been put somewhere and stands still (teaching's poses, the start
of a servo), a real system waits for a frame taken there before it measures: :meth:`Camera.flush` empties the
FIFO, and the frames then still in flight are all of the pose the arm now holds. The render of a still pose
is the same every time, so those are copies of one render (:meth:`CellRenderer.render_still`, which gives the
progressive profile its 8 samples); each gets its own noise as it comes out.

Rendering ahead (``render_ahead``): the frame of cycle t is drawn in the renderer's GL thread while the vision
and the law work on the frame of cycle t − 1, so each frame reaches the vision one cycle after it was taken:
exactly the FIFO with ``latency_cycles`` + 1, its last frame still being drawn.
"""

from __future__ import annotations

from collections import deque
from concurrent.futures import Future

import numpy as np

from vs_lines import cell as vc
from vs_lines import settings
from vs_lines.cell.render import Profile
from vs_lines.model.imaging import Imaging
from vs_lines.plants.cell_imaging import LensMap, form_image, lens_map


class Camera:
    """The eye-in-hand camera of ``cell`` with the ``imaging`` of its frames, rendered with ``profile`` (ahead
    of the vision by one cycle with ``render_ahead``, by default as ``[cell] render_ahead``)."""

    def __init__(self, cell: vc.Cell, profile: Profile, imaging: Imaging,
                 render_ahead: bool = settings.RENDER_AHEAD.default) -> None:
        camera = cell.config.camera
        self.lens: LensMap | None = None
        if imaging.distorted:
            self.lens = lens_map(vc.camera_intrinsics(cell), camera.width, camera.height, imaging.distortion)
        self.renderer = vc.make_renderer(cell, profile=profile, size=self.lens.size if self.lens else None,
                                         wide=self.lens is not None)
        self.imaging = imaging
        self.render_ahead = render_ahead
        self.rng = np.random.default_rng(imaging.seed)
        self._in_flight: deque[np.ndarray | Future[np.ndarray]] = deque()  # renders taken, not yet delivered
        self._flushed = True
        self.formation_ms: dict[str, float] = {}  #: the last frame's image formation, by step [ms]

    @property
    def delay(self) -> int:
        """Cycles from taking a frame to its reaching the vision: ``latency_cycles``, + 1 rendering ahead."""
        return self.imaging.latency_cycles + int(self.render_ahead)

    def frame(self) -> np.ndarray:
        """The frame (H, W, 3) uint8 that arrives now: taken :attr:`delay` frames ago."""
        if self._flushed:  # the pose has been held for as long as a frame is in flight
            self._in_flight.extend([self.renderer.render_still()] * (self.delay + 1))
            self._flushed = False
        else:
            self._in_flight.append(self.renderer.render_async() if self.render_ahead else self.renderer.render())
        taken = self._in_flight.popleft()
        render = taken.result() if isinstance(taken, Future) else taken
        self.formation_ms = {}
        return form_image(render, self.imaging, self.lens, self.rng, self.formation_ms)

    def flush(self) -> None:
        """Drop the frames in flight: the next frame is of the cell as it is now (the arm put there, at rest)."""
        self._in_flight.clear()
        self._flushed = True

    def close(self) -> None:
        """Release the renderer's GL context."""
        self.renderer.close()
