"""The vision pipeline of one camera: detect the trihedron, track it frame to frame, and hand the controller
its :class:`~vs_lines.geometry.LineFeatures`.

Per frame: find the laser spot near its last position, search each edge along the normals of its predicted
line (constant velocity from the last two frames, and where that fails where it was last seen: the arm
stopped or put somewhere; :mod:`vs_lines.vision.edges`), intersect the three lines at
the junction, check the image is still a fork in the x → y → z order, and compute h̲_i (eq 16), u̲_i (§4.4),
u̲_l and s (§4.2). A line that is not found, or a picture that is no longer a consistent fork, triggers a
detection in the same frame (after a check for black, saturated or featureless images); detected edges get
their identity from the plates' shades (:mod:`vs_lines.vision.identity`), tracked ones keep it.

With a distorting lens the vision works in ideal (undistorted) pixels (:mod:`vs_lines.vision.lens`): the
lines, junction and spot it reports are those of the pinhole camera K.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from vs_lines.geometry import LaserLine
from vs_lines.geometry.distortion import is_distorted
from vs_lines.geometry.orientation import INSIDE_OCTANT
from vs_lines.geometry.vectors import Array
from vs_lines.vision.config import VisionConfig
from vs_lines.vision.detect import Junction, detect_forks
from vs_lines.vision.edges import Rays, rays_between, track_rays, visible_lengths
from vs_lines.vision.features import line_features
from vs_lines.vision.identity import DEFAULT_SHADES, PlateShades, identify, sector_shades, taught_shades
from vs_lines.vision.image import check_image, image_problem
from vs_lines.vision.lens import Lens
from vs_lines.vision.lines2d import complex_directions, directions_of, junction_point
from vs_lines.vision.result import EDGE_NAMES, Status, VisionResult, failure
from vs_lines.vision.spot import NO_SPOT, detect_spot, edges_off_spot, laser_band, track_spot

_MAX_REFINED = 3  # most forks refined per detection, best matching first
_GROW_PX = 24.0  # how much farther than last frame each edge is searched [px]
_REFINE_PASSES = 2  # moving-edges passes that refine a detection
_COLLINEAR = 0.05  # sine of the angle by which two edges may seem out of order when nearly collinear
_FOLLOWING = np.array([1, 2, 0])  # the edge after each, counter-clockwise on screen: x → y → z → x


class Tracker:
    """Detects and tracks the trihedron and the laser spot in the images of one camera.

    Args:
        K: (3, 3) camera intrinsics [px].
        config: detection, tracking and spot settings.
        shades: the plates' shades that fix which edge is x, y, z (see :meth:`teach`).
        laser_line: the learned laser image line (s is NaN until one is set).
        epsilon: the §4.4 sign, −1 for a concave corner seen from inside the octant.
        distortion: the lens's (k1, k2, p1, p2, k3), OpenCV's model (None or zeros: a pinhole camera).
    """

    def __init__(self, K: Array, config: VisionConfig | None = None, shades: PlateShades = DEFAULT_SHADES,
                 laser_line: LaserLine | None = None, epsilon: float = INSIDE_OCTANT,
                 distortion: tuple[float, ...] | Array | None = None) -> None:
        self.K = np.asarray(K, dtype=float)
        self.lens = Lens(self.K, distortion) if distortion is not None and is_distorted(distortion) else None
        self._K_inv = np.linalg.inv(self.K)
        self.config = config or VisionConfig()
        self.shades = shades
        self.laser_line = laser_line
        self.epsilon = epsilon
        self._rays: Rays | None = None
        self._previous: Rays | None = None  # the rays one frame earlier, for a constant-velocity prediction
        self._spot: Array = NO_SPOT.pixel
        self._spot_threshold: float | None = None  # the redness the tracked spot was detected with
        self._band: tuple[LaserLine, tuple[int, int], np.ndarray] | None = None  # the laser line's band, cached
        self._edges = self.config.edges  # the edge search, kept off this frame's spot (larger up close)

    def reset(self) -> None:
        """Forget the tracked lines and spot: the next frame runs a detection."""
        self._rays, self._previous, self._spot, self._spot_threshold = None, None, NO_SPOT.pixel, None

    def teach(self, image: np.ndarray, result: VisionResult) -> PlateShades:
        """Take the plate shades of ``image`` at ``result`` (its x, y, z identities) as the reference."""
        directions = directions_of(result.lines_px)
        self.shades = taught_shades(self._ideal(check_image(image)), result.junction_px, directions,
                                    self.shades.max_mismatch, result.spot_px, self._edges.spot_skip_px)
        return self.shades

    def track(self, image: np.ndarray) -> VisionResult:
        """One frame: track from the last frame, or detect when there is nothing to track or it was lost."""
        image = check_image(image)
        try:
            return self._track(image)
        except cv2.error as err:  # OpenCV never gets to raise through the pipeline
            self.reset()
            return failure(Status.BAD_IMAGE, f"image analysis failed: {err}", ("trihedron", "laser spot"))

    def detect(self, image: np.ndarray) -> VisionResult:
        """Detect in the whole image, ignoring what was tracked."""
        self.reset()
        return self.track(image)

    def _track(self, image: np.ndarray) -> VisionResult:
        spot = self._find_spot(image)
        lost: tuple[str, ...] = ()
        if self._rays is not None:
            rays, lost = self._follow(image, self._predicted(image.shape[:2], self._previous), spot)
            if rays is None and self._previous is not None:  # the motion stopped or jumped: where last seen
                rays, _ = self._follow(image, self._predicted(image.shape[:2], None), spot)
            if rays is not None:
                return self._result(rays, spot, Status.TRACKED)
        return self._detect(image, spot, lost)

    def _follow(self, image: np.ndarray, predicted: Rays, spot: Array) -> tuple[Rays | None, tuple[str, ...]]:
        """The ``predicted`` rays tracked in ``image``, restarted at their junction; None and what was lost
        where an edge is not found or the fork is not consistent."""
        fit = track_rays(image, predicted, self._edges, spot, self.lens)
        if not fit.found.all():
            return None, tuple(name for name, found in zip(EDGE_NAMES, fit.found, strict=True) if not found)
        rays = _at_junction(fit.rays)
        return (rays, ()) if self._consistent(rays, image.shape[:2]) else (None, ("junction",))

    def _ideal(self, image: np.ndarray) -> np.ndarray:
        """The image as the pinhole camera K sees it (itself without a lens)."""
        return self.lens.undistorted(image) if self.lens is not None else image

    def _detect(self, image: np.ndarray, spot: Array, lost: tuple[str, ...]) -> VisionResult:
        view = self._ideal(image)  # detection's segments and shades in ideal pixels; refinement samples the image
        problem = image_problem(view, self.config.image)  # checked only here: tracking fails on such images
        if problem is not None:
            self.reset()
            return failure(Status.BAD_IMAGE, f"{problem}: nothing can be seen", ("trihedron", "laser spot"))
        forks, most_rays = detect_forks(view, self.config.detect)
        # forks whose faces match the plates, best first: checked before the costly refinement
        candidates: list[tuple[float, int, Junction]] = []
        for fork in forks:
            identity = identify(sector_shades(view, fork.point, fork.directions, spot, self._edges.spot_skip_px),
                                self.shades)
            if identity.mismatch <= self.shades.max_mismatch:
                candidates.append((identity.mismatch, len(candidates), fork))
        for _, _, fork in sorted(candidates)[:_MAX_REFINED]:
            rays = self._refine(image, fork, spot)
            if rays is None:
                continue
            identity = identify(sector_shades(view, rays.start, directions_of(rays.lines), spot,
                                              self._edges.spot_skip_px), self.shades)
            if identity.mismatch <= self.shades.max_mismatch:
                order = [(edge - identity.shift) % 3 for edge in range(3)]
                return self._result(rays.take(order), spot, Status.DETECTED)
        self._rays = self._previous = None
        return self._missing(lost, most_rays, len(forks), spot)

    def _missing(self, lost: tuple[str, ...], most_rays: int, forks: int, spot: Array) -> VisionResult:
        """PARTIAL when tracked edges were lost or only two edges meet at a junction, else NO_TRIHEDRON."""
        spot_seen = bool(np.all(np.isfinite(spot)))
        missing = (lost or ("trihedron",)) + (() if spot_seen else ("laser spot",))
        notes = [f"{', '.join(lost)} lost"] if lost else []
        if forks:
            notes.append(f"{forks} junction(s) of 3 edges rejected: their faces do not match the plates' shades")
        elif most_rays == 2:
            notes.append("only 2 edges meet at a junction in view (the third is hidden or out of view)")
        else:
            notes.append("no junction of 3 edges in view")
        if not spot_seen:
            notes.append("laser spot not seen")
        status = Status.PARTIAL if lost or (most_rays == 2 and not forks) else Status.NO_TRIHEDRON
        return failure(status, "; ".join(notes), missing, spot)

    def _refine(self, image: np.ndarray, fork: Junction, spot: Array) -> Rays | None:
        ends = fork.point + np.maximum(fork.reach, 20.0)[:, None] * fork.directions
        rays = rays_between(image, fork.point, ends, lens=self.lens)
        for _ in range(_REFINE_PASSES):
            fit = track_rays(image, rays, self._edges, spot, self.lens)
            if not fit.found.all():
                return None
            rays = _at_junction(fit.rays)
        return rays if self._consistent(rays, image.shape[:2], cyclic=False) else None

    def _predicted(self, shape: tuple[int, int], previous: Rays | None) -> Rays:
        """The rays extrapolated at constant velocity (junction position and edge angles) from the ``previous``
        frame's to the last (None: where last seen), searched ``_GROW_PX`` farther than last seen."""
        assert self._rays is not None
        previous = previous or self._rays
        start = 2.0 * self._rays.start - previous.start  # (2,), shared by the three rays
        now = complex_directions(self._rays.lines)
        turned = now * now * complex_directions(previous.lines).conjugate()  # now, turned as much again
        turned /= np.abs(turned)
        dx, dy = turned.real, turned.imag
        lines = np.column_stack([dy, -dx, dx * start[1] - dy * start[0]])  # normal (d_y, −d_x) through start
        lengths = np.minimum(self._rays.lengths + _GROW_PX, visible_lengths(start, directions_of(lines), shape))
        return Rays(lines, start, lengths, self._rays.steps)

    def _consistent(self, rays: Rays, shape: tuple[int, int], cyclic: bool = True) -> bool:
        """A fork (every angle > 90° less a margin) inside the image and, once identified, in x → y → z
        order: counter-clockwise on screen (a_x b_y − a_y b_x < 0 with image y down), allowing nearly
        collinear edges (a view close to a plate's plane) a small margin."""
        height, width = shape
        x, y = rays.start
        if not (-0.5 <= x <= width - 0.5 and -0.5 <= y <= height - 0.5):
            return False
        d = complex_directions(rays.lines)
        pairs = d.conjugate() * d[_FOLLOWING]  # real part: cosine of each angle, imaginary: its sine
        if not (pairs.real < math.cos(math.radians(self.config.detect.min_angle_deg - 10.0))).all():
            return False
        return not cyclic or bool((pairs.imag < _COLLINEAR).all())

    def _spot_band(self, shape: tuple[int, int]) -> np.ndarray | None:
        """The band of the image around the learned laser line where the spot can be (None before it is
        learned); computed once per line and image size."""
        if self.laser_line is None:
            return None
        if self._band is None or self._band[0] is not self.laser_line or self._band[1] != shape:
            self._band = (self.laser_line, shape, laser_band(shape, self.laser_line, self.lens))
        return self._band[2]

    def _find_spot(self, image: np.ndarray) -> Array:
        """The spot in ideal pixels (tracked in the image's own pixels; detected on the learned laser line's
        band once there is one)."""
        band = self._spot_band(image.shape[:2])
        spot = (track_spot(image, self._spot, self.config.spot, self._spot_threshold, band)
                if np.all(np.isfinite(self._spot)) else detect_spot(image, self.config.spot, band))
        self._spot = spot.pixel
        self._spot_threshold = spot.threshold if math.isfinite(spot.threshold) else None
        self._edges = edges_off_spot(self.config.edges, spot)
        return self.lens.to_ideal(spot.pixel) if self.lens is not None else spot.pixel

    def _result(self, rays: Rays, spot: Array, status: Status) -> VisionResult:
        self._previous = self._rays  # the last frame's rays, tracked or detected (None after a loss)
        self._rays = rays
        lines, junction = rays.lines, rays.start
        features = line_features(lines, junction, spot, self.K, self.laser_line, self.epsilon, self._K_inv)
        seen = math.isfinite(spot[0]) and math.isfinite(spot[1])
        missing = () if seen else ("laser spot",)
        message = f"{status.value}: 3 edges, junction" + (", laser spot" if seen else "; laser spot not seen")
        return VisionResult(status, message, missing, features, lines.copy(), junction.copy(), spot,
                            rays.lengths.copy())


def _at_junction(rays: Rays) -> Rays:
    """The rays restarted at the least-squares junction of their lines."""
    return Rays(rays.lines, junction_point(rays.lines), rays.lengths, rays.steps)
