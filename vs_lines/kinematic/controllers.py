"""The control laws the simulator can run: the paper's (``plucker``) and the baselines, on the same ideal
measurements. Each baseline is a pure function of :mod:`vs_lines.control`; this module only feeds it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vs_lines.control.law import PluckerCommand
from vs_lines.control.line_ibvs import INTERACTION_AT, line_ibvs_control, stacked_interaction, supporting_plane
from vs_lines.control.pbvs import estimate_pose, pbvs_control
from vs_lines.control.point_ibvs import point_ibvs_control, stacked_point_interaction
from vs_lines.errors import ScenarioError
from vs_lines.geometry.camera import view_line
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.observe import Observation
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.validation import Spec, check_fields

CONTROLLERS = ("plucker", "line-ibvs", "point-ibvs", "pbvs")
#: Ranges of :class:`BaselineConfig`'s fields.
BASELINE_FIELDS = {"gain": Spec("float", low=0.0, open_low=True, unit="1/s"),
                   "interaction_at": Spec("choice", choices=INTERACTION_AT)}


@dataclass(frozen=True)
class BaselineConfig:
    """Gain λ [1/s] of the baselines, and where the IBVS interaction matrices are taken (their depths: the
    simulator's true ones at ``current``, the taught ones at ``desired``, the average matrix at ``mean``)."""

    gain: float = 1.0
    interaction_at: str = "desired"

    def __post_init__(self) -> None:
        check_fields(self, BASELINE_FIELDS, ScenarioError)


def baseline_command(name: str, config: BaselineConfig, current: Observation, desired: Observation,
                     camera: IdealCamera, laser: LaserPointer | None) -> PluckerCommand:
    """The camera screw of baseline ``name`` (its parts reported as the paper's relative screw, V_l = 0)."""
    if name == "line-ibvs":
        screw = _line_ibvs(config, current, desired)
    elif name == "point-ibvs":
        screw = _point_ibvs(config, current, desired)
    elif name == "pbvs":
        if laser is None:
            raise ScenarioError("--controller pbvs needs the laser ([laser] enabled = true) to estimate the depth")
        screw = pbvs_control(_pose(current, camera, laser), _pose(desired, camera, laser), config.gain)
    else:
        raise ScenarioError(f"--controller {name!r}: choose one of {', '.join(CONTROLLERS)}")
    return PluckerCommand(screw, -screw[..., 3:], -screw[..., :3], np.zeros_like(screw[..., :3]))


def _interaction(config: BaselineConfig, at_current: Array, at_desired: Array) -> Array:
    if config.interaction_at == "current":
        return at_current
    if config.interaction_at == "desired":
        return np.broadcast_to(at_desired, at_current.shape)
    return 0.5 * (at_current + at_desired)


def _line_ibvs(config: BaselineConfig, current: Observation, desired: Observation) -> Array:
    c, d = current.features, desired.features
    L = _interaction(config, stacked_interaction(c.h, supporting_plane(c.u, c.h, current.depth)),
                     stacked_interaction(d.h, supporting_plane(d.u, d.h, desired.depth)))
    return line_ibvs_control(c.h, d.h, L, config.gain)


def _point_ibvs(config: BaselineConfig, current: Observation, desired: Observation) -> Array:
    L = _interaction(config, stacked_point_interaction(current.points_xy, current.points_depth),
                     stacked_point_interaction(desired.points_xy, desired.points_depth))
    return point_ibvs_control(current.points_xy, desired.points_xy, L, config.gain)


def _pose(obs: Observation, camera: IdealCamera, laser: LaserPointer) -> Array:
    """T_camera_part estimated from the image and the calibrated laser (PBVS's measurement)."""
    f = obs.features
    spot_ray = view_line(np.linalg.inv(camera.K), obs.spot_px)
    return estimate_pose(f.u, f.junction, spot_ray, laser.origin, laser.direction)
