"""Teaching by showing, in the ideal simulator: the desired features, the laser line and k (§4.2).

At the desired pose the camera records the desired features; then it makes a small known motion along the
junction's view line u̲_l*, recording the laser spot: the spots give the laser's image line (Remark 3) and the
slope of s against the displacement gives k (Prop. 4, eq 51). Nothing is read from the laser's ground truth.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vs_lines.control.depth import identify_depth_gain
from vs_lines.errors import VsLinesError
from vs_lines.geometry.features import LineFeatures
from vs_lines.geometry.laser import LaserLine, fit_laser_line
from vs_lines.geometry.se3 import make_pose, so3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.observe import Observation, observe
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.model.part import LineSet

#: Camera displacements along u̲_l* while learning the laser line [m].
TEACH_STEPS_M = np.linspace(-0.01, 0.01, 9)


class Teaching(NamedTuple):
    """What the desired pose teaches: desired features (with s* = 0), the laser line, k [px/m], and the whole
    desired observation (the baselines' desired points, depths and pose)."""

    desired: LineFeatures
    laser_line: LaserLine | None
    k: float
    observation: Observation


def teach(
    T_part_desired: Array, lines: LineSet, camera: IdealCamera, laser: LaserPointer | None
) -> Teaching:
    """Record the desired features at ``T_part_desired`` (4, 4) and learn the laser line and k there."""
    first = observe(T_part_desired, lines, camera, laser or LaserPointer(), None)
    if not bool(first.in_view):
        raise VsLinesError("at the desired pose the lines are not all in view: move the desired pose "
                           "([desired] distance, view_direction) or widen [camera] fovy")
    if laser is None or lines.junction is None:
        return Teaching(first.features, None, 1.0, first)
    spots = observe(motion_poses(T_part_desired, first.features.junction), lines, camera, laser, None).spot_px
    if not np.all(np.isfinite(spots)):
        raise VsLinesError("the laser spot misses the part (or the image) at the desired pose: aim [laser] "
                           "direction at a face of the part")
    laser_line = fit_laser_line(spots, origin_px=first.spot_px)
    # A camera step of +δ along u̲_l moves the scene by −δ relative to the camera (the paper's sign).
    k = identify_depth_gain(-TEACH_STEPS_M, laser_line.coordinate(spots))
    desired = observe(T_part_desired, lines, camera, laser, laser_line)
    return Teaching(desired.features, laser_line, k, desired)


#: Frames of the camera held still at the taught pose, for the noise floor.
STILL_FRAMES = 20
#: Frames of the camera turned about its optical centre, for the noise floor (:func:`dither_rotations`).
DITHER_FRAMES = 24
#: The image motion those turns span [px]: sub-pixel shifts of every image line, the placements a servoed
#: camera comes back within (turns of a pixel or more sample the vision's absolute error, ≈ 10× larger).
DITHER_PX = (0.005, 0.05)


def dither_rotations(focal_px: float, frames: int = DITHER_FRAMES) -> Array:
    """(N, 3, 3) small rotations R of the camera about its optical centre (new axes in the old frame).

    A render without sensor noise gives the same image at the same pose, and the teaching motion along u̲_l
    keeps every image line in place: neither samples where a line falls between pixels, which is most of a
    noise-free render's error. A sub-pixel turn does, and its true features are known without depth
    (:func:`vs_lines.geometry.features.turned_features`). Axes spread evenly over the sphere (a Fibonacci
    lattice), image motions over ``DITHER_PX``, all deterministic.
    """
    i = np.arange(frames) + 0.5
    z = 1.0 - 2.0 * i / frames
    azimuth = i * np.pi * (3.0 - np.sqrt(5.0))
    axes = np.stack([np.sqrt(1.0 - z**2) * np.cos(azimuth), np.sqrt(1.0 - z**2) * np.sin(azimuth), z], -1)
    low, high = DITHER_PX
    motion_px = low + (high - low) * np.remainder(i * (np.sqrt(5.0) - 1.0) / 2.0, 1.0)
    return so3_exp(axes * (motion_px / focal_px)[:, None])


class TeachingPoses(NamedTuple):
    """Where teaching measures the noise floor (each (N, 4, 4), T_part_camera or T_world_camera)."""

    still: Array  #: the taught pose, repeated
    motion: Array  #: the teaching motion's steps along u̲_l (``TEACH_STEPS_M``)
    turned: Array  #: the taught pose turned by ``rotations`` about the optical centre
    rotations: Array  #: (N, 3, 3) those turns (:func:`dither_rotations`)


def teaching_poses(T_desired: Array, u_l: Array, focal_px: float, still_frames: int = STILL_FRAMES) -> TeachingPoses:
    """The poses of the noise floor around the taught pose ``T_desired`` (4, 4), given the junction's view line
    ``u_l`` (camera frame) and the camera's focal length [px]."""
    rotations = dither_rotations(focal_px)
    turned = T_desired @ make_pose(rotations, np.zeros((len(rotations), 3)))
    return TeachingPoses(np.broadcast_to(T_desired, (still_frames, 4, 4)), motion_poses(T_desired, u_l), turned,
                         rotations)


def motion_poses(T_desired: Array, u_l: Array) -> Array:
    """(M, 4, 4) the teaching motion: ``T_desired`` moved by each of ``TEACH_STEPS_M`` along ``u_l`` (camera
    frame)."""
    steps = make_pose(np.broadcast_to(np.eye(3), (len(TEACH_STEPS_M), 3, 3)), TEACH_STEPS_M[:, None] * u_l)
    return T_desired @ steps
