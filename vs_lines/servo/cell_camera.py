"""The eye-in-hand camera of a cell: the renderer (wide where the lens distorts), the image formation of every
frame (:mod:`vs_lines.servo.cell_imaging`) and the frames in flight (latency).

Latency: a frame taken at cycle t reaches the vision at cycle t + ``latency_cycles``; the camera holds the
frames in flight in a FIFO. When the arm has been put somewhere and stands still (teaching's poses, the start
of a servo), a real system waits for a frame taken there before it measures: :meth:`Camera.flush` empties the
FIFO, and the frames then still in flight are all of the pose the arm now holds. The render of a still pose
is the same every time, so those are copies of one render; each gets its own noise as it comes out.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from vs_lines import cell as vc
from vs_lines.cell.render import Profile
from vs_lines.servo.cell_imaging import LensMap, form_image, lens_map
from vs_lines.servo.imaging import Imaging


class Camera:
    """The eye-in-hand camera of ``cell`` with the ``imaging`` of its frames, rendered with ``profile``."""

    def __init__(self, cell: vc.Cell, profile: Profile, imaging: Imaging) -> None:
        camera = cell.config.camera
        self.lens: LensMap | None = None
        if imaging.distorted:
            self.lens = lens_map(vc.camera_intrinsics(cell), camera.width, camera.height, imaging.distortion)
        self.renderer = vc.make_renderer(cell, profile=profile, size=self.lens.size if self.lens else None,
                                         wide=self.lens is not None)
        self.imaging = imaging
        self.rng = np.random.default_rng(imaging.seed)
        self._in_flight: deque[np.ndarray] = deque()  # ideal renders taken, not yet delivered

    def frame(self) -> np.ndarray:
        """The frame (H, W, 3) uint8 that arrives now: taken ``latency_cycles`` frames ago."""
        render = self.renderer.render()
        if not self._in_flight:  # just flushed: the pose has been held for as long as a frame is in flight
            self._in_flight.extend([render] * self.imaging.latency_cycles)
        self._in_flight.append(render)
        return form_image(self._in_flight.popleft(), self.imaging, self.lens, self.rng)

    def flush(self) -> None:
        """Drop the frames in flight: the next frame is of the cell as it is now (the arm put there, at rest)."""
        self._in_flight.clear()

    def close(self) -> None:
        """Release the renderer's GL context."""
        self.renderer.close()
