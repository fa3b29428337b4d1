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
from vs_lines.geometry.se3 import make_pose
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.observe import Observation, observe
from vs_lines.kinematic.part import LineSet
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer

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
    spots = observe(teaching_poses(T_part_desired, first.features.junction, 0)[1], lines, camera, laser,
                    None).spot_px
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


def teaching_poses(T_part_desired: Array, u_l: Array, still_frames: int = STILL_FRAMES) -> tuple[Array, Array]:
    """The poses teaching measures the noise floor at: ``still_frames`` times the taught pose (N, 4, 4), and
    the teaching motion's steps along the junction's view line ``u_l`` (camera frame) (M, 4, 4)."""
    still = np.broadcast_to(T_part_desired, (still_frames, 4, 4))
    steps = make_pose(np.broadcast_to(np.eye(3), (len(TEACH_STEPS_M), 3, 3)), TEACH_STEPS_M[:, None] * u_l)
    return still, T_part_desired @ steps
