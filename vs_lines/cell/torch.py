"""The welding torch of the shop-floor scene: clamped to the flange beside the camera, the camera and the laser
pointer on its bracket, its contact tip the tool point (TCP).

Geometry in the camera frame (computer-vision axes: x right, y down, z forward; the flange is 4 cm behind the
optical centre, :mod:`vs_lines.model.arm`). The torch lies under the camera (+y) and its axis aims at the point of
the optical axis ``AIM_DEPTH`` ahead, where the junction is at the default taught view: the TCP's axis passes
through the junction there, ``standoff`` short of it (the approach standoff; welding moves the TCP in).
Its tip stops where the torch leaves the default 60° lens's view with a margin, so the image never shows it;
the self-occlusion rays (:mod:`vs_lines.cell.occlusion`) see it as they see the arm (geom group 1), so a wider
lens that does show it is caught.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from vs_lines.cell.config import DEFAULT_VIEW_DISTANCE, CellConfig
from vs_lines.geometry import look_at
from vs_lines.geometry.vectors import Array

TORCH_BODY = "torch"
TCP_SITE = "tcp"
AIM_DEPTH = DEFAULT_VIEW_DISTANCE  #: [m] along the optical axis, where the torch's axis crosses it
_BASE = np.array([0.0, 0.11, -0.04])  #: [m] the torch axis at the flange's plane, below the camera
_TIP_SHARE = 0.22  #: the tip sits this share of the way from ``_BASE`` to the aim point
_BODY_BACK_M = 0.12  #: [m] the torch body reaches this far behind its base (the hose connector)
_NOZZLE_M = 0.035  #: [m] nozzle length
_GREY, _COPPER = [0.12, 0.12, 0.13, 1.0], [0.72, 0.52, 0.30, 1.0]


def torch_axis() -> tuple[Array, Array]:
    """The TCP (3,) [m] and the torch's unit axis (3,) toward the aim point, camera frame."""
    aim = np.array([0.0, 0.0, AIM_DEPTH])
    tip = _BASE + _TIP_SHARE * (aim - _BASE)
    return tip, (aim - tip) / np.linalg.norm(aim - tip)


def T_camera_tcp() -> Array:
    """(4, 4) the TCP in the camera frame: origin at the contact tip, z along the torch toward the work, x
    along the camera's x."""
    tip, axis = torch_axis()
    T = look_at(tip, axis, [0.0, -1.0, 0.0])  # image up (−y) as the TCP's −y: x stays the camera's x
    return T


def standoff() -> float:
    """[m] from the TCP to the aim point (the junction at the default taught view)."""
    tip, _ = torch_axis()
    return float(np.linalg.norm(np.array([0.0, 0.0, AIM_DEPTH]) - tip))


def view_margin_deg(fovy_deg: float, radius_m: float = 0.012) -> float:
    """How far [deg] the torch's nearest side stays below the image's lower border for a lens of vertical
    field ``fovy_deg`` (negative: the image shows it)."""
    tip, _ = torch_axis()
    below = math.degrees(math.atan2(tip[1], tip[2]) - math.asin(radius_m / np.linalg.norm(tip)))
    return below - fovy_deg / 2


def _segment(spec_body: mujoco.MjsBody, T_flange_camera: Array, start: Array, end: Array, radius: float,
             rgba: list[float], name: str) -> None:
    """A cylinder from ``start`` to ``end`` (camera frame [m]) on the body (whose frame is the flange's)."""
    a = T_flange_camera[:3, :3] @ start + T_flange_camera[:3, 3]
    b = T_flange_camera[:3, :3] @ end + T_flange_camera[:3, 3]
    spec_body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CYLINDER, fromto=[*a, *b], size=[radius, 0, 0],
                       rgba=rgba, group=1, contype=0, conaffinity=0, density=300.0)


def add_torch(spec: mujoco.MjSpec, flange: mujoco.MjsBody, config: CellConfig) -> None:
    """The torch, its bracket to the camera and laser, and the ``tcp`` site, on a fixed child body of the
    flange (gravity compensated like the arm)."""
    T = config.rig.T_flange_camera
    body = flange.add_body(name=TORCH_BODY, gravcomp=1.0)
    tip, axis = torch_axis()
    nozzle = tip - _NOZZLE_M * axis
    _segment(body, T, _BASE - _BODY_BACK_M * axis, nozzle, 0.016, _GREY, "torch_body")
    _segment(body, T, nozzle, tip - 0.006 * axis, 0.011, _COPPER, "torch_nozzle")
    _segment(body, T, tip - 0.006 * axis, tip, 0.004, _COPPER, "torch_contact_tip")
    _segment(body, T, _BASE - (_BODY_BACK_M + 0.10) * axis + [0, 0.03, 0], _BASE - _BODY_BACK_M * axis, 0.012,
             [0.05, 0.05, 0.05, 1.0], "torch_hose")
    clamp = np.array([0.0, 0.5 * _BASE[1], -0.035])  # the bracket from the camera housing to the torch
    _segment(body, T, clamp - [0, 0.5 * _BASE[1], 0], clamp + [0, 0.5 * _BASE[1], 0], 0.008, [0.5, 0.5, 0.52, 1],
             "torch_bracket")
    _segment(body, T, np.array([0.0, 0.0, -0.035]), np.array([config.laser.baseline_m, 0.0, -0.035]), 0.006,
             [0.5, 0.5, 0.52, 1], "laser_bracket")
    T_flange_tcp = T @ T_camera_tcp()
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, T_flange_tcp[:3, :3].ravel())
    body.add_site(name=TCP_SITE, pos=T_flange_tcp[:3, 3], quat=quat, size=[0.003, 0, 0], group=3)
