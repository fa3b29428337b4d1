"""The welding cell as a ``mujoco.MjSpec``: floor, lights, the arm (the UR5 by default) on its base, the
trihedron on its fixture, the eye-in-hand camera and laser on the flange, the laser spot marker and an overview
camera; in the shop-floor scene (``[scene]``) also the torch, the table, lamps, clutter and the part's dressing
(:mod:`vs_lines.cell.shop`).

Geom groups: 0 = part, fixture and floor (the only geoms the laser ray sees), 1 = arm and tools, 2 = laser
spot.
MuJoCo cameras look along −z with y up; the computer-vision camera frame (x right, y down, z forward) is the
MuJoCo camera frame turned by π about x: R_world_cv = R_world_mjcam · diag(1, −1, −1). This module and
:mod:`vs_lines.cell.state` are the only places where that conversion happens.
"""

from __future__ import annotations

import mujoco
import numpy as np

from vs_lines.cell.assets import arm_for_mujoco, part_model_path
from vs_lines.cell.bend import bend_plates
from vs_lines.cell.board import add_board
from vs_lines.cell.config import CameraConfig, CellConfig
from vs_lines.cell.errors import CellError
from vs_lines.cell.shop import (
    PLATES,
    add_clutter,
    add_hall,
    add_lamps,
    add_marker_lines,
    add_table,
    add_tack_welds,
    dress_plates,
    plate_length,
)
from vs_lines.cell.spot_marker import RING_HALF_THICKNESS_M, RING_STEP_M, SPOT_RGB, spot_rings
from vs_lines.cell.torch import add_torch
from vs_lines.geometry import look_at
from vs_lines.geometry.laser import laser_beam
from vs_lines.geometry.vectors import Array

PART_PREFIX = "part/"
EYE_CAMERA = "eye"
OVERVIEW_CAMERA = "overview"
SPOT_BODY = "laser_spot"
PART_BODY = PART_PREFIX + "part"
#: Mujoco camera axes in computer-vision axes (and back): a rotation by π about x.
CV_FROM_MJ = np.diag([1.0, -1.0, -1.0])
#: Time constant of the joint velocity servos [s].
SERVO_TIME_CONSTANT = 0.004


def quat(R: Array) -> Array:
    """The unit quaternion (w, x, y, z) of a rotation matrix."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).ravel())
    return q


def robot_prefix(config: CellConfig) -> str:
    """The prefix of the arm's bodies and joints in the cell: ``ur5/`` for the UR5 (``ur5/upper_arm_link``)."""
    return config.rig.name.lower() + "/"


def _robot_spec(config: CellConfig) -> mujoco.MjSpec:
    """The arm's MjSpec, compiled once on its own so that a model MuJoCo refuses (a body without inertia, an
    asset it cannot open) is bad input naming the model file and MuJoCo's element, not a traceback.

    Raises:
        CellError: MuJoCo's message, after the model file's name.
    """
    try:
        robot = mujoco.MjSpec.from_string(arm_for_mujoco(config.rig))
        robot.compile()
    except ValueError as exc:
        reason = " ".join(str(exc).split())
        raise CellError(f"the {config.rig.name} model {config.rig.chain.path}: MuJoCo cannot build it: {reason}"
                        ) from None
    return robot


def _add_robot(spec: mujoco.MjSpec, config: CellConfig) -> None:
    robot = _robot_spec(config)
    for geom in robot.geoms:
        geom.group, geom.contype, geom.conaffinity = 1, 0, 0
        geom.rgba = [0.70, 0.72, 0.75, 1.0]
    for body in robot.bodies:
        body.gravcomp = 1.0
    for joint in robot.joints:
        joint.armature = 0.01  # [kg m²] rotor inertia, keeps the wrist servos well conditioned
    T = config.rig.T_world_base
    frame = spec.worldbody.add_frame(pos=T[:3, 3], quat=quat(T[:3, :3]))
    spec.attach(robot, prefix=robot_prefix(config), frame=frame)
    if T[2, 3] > 0.01:  # a raised base stands on a pedestal (group 1, like the arm: the occlusion rays see it)
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, fromto=[T[0, 3], T[1, 3], 0.0, *T[:3, 3]],
                                size=[0.09, 0, 0], rgba=[0.3, 0.3, 0.32, 1], group=1, contype=0, conaffinity=0)


def _lens(camera: CameraConfig) -> dict[str, object]:
    """MuJoCo's camera attributes for the configured intrinsics: its fovy, or, for (fx, fy, cx, cy), focal and
    principal point in pixels (MuJoCo's principal point is the image centre minus an offset, cx = (W − 1)/2 −
    offset_x and cy = (H − 1)/2 − offset_y, checked against the vision in the tests) on a
    sensor of 10 µm pixels (only their ratio to the focal length matters)."""
    if camera.pinhole is None:
        return {"fovy": camera.fovy_deg}
    fx, fy, cx, cy = camera.pinhole
    return {"sensor_size": [camera.width * 1e-5, camera.height * 1e-5], "focal_pixel": [fx, fy],
            "principal_pixel": [(camera.width - 1) / 2.0 - cx, (camera.height - 1) / 2.0 - cy]}


def _flange_body(spec: mujoco.MjSpec, config: CellConfig) -> mujoco.MjsBody:
    """The body whose frame is the flange: the flange body itself, or, for an MJCF site, a fixed body
    ``<site>_body`` added to the site's body at the site's pose (as MuJoCo compiles it)."""
    name = robot_prefix(config) + config.rig.flange_frame
    body = spec.body(name)
    if body is not None:
        return body
    model = spec.compile()
    site = model.site(name)
    parent = spec.body(model.body(int(site.bodyid[0])).name)
    return parent.add_body(name=name + "_body", pos=site.pos.copy(), quat=site.quat.copy(), gravcomp=1.0)


def _add_tools(spec: mujoco.MjSpec, config: CellConfig) -> None:
    flange = _flange_body(spec, config)
    T = config.rig.T_flange_camera
    flange.add_camera(name=EYE_CAMERA, pos=T[:3, 3], quat=quat(T[:3, :3] @ CV_FROM_MJ),
                      resolution=[config.camera.width, config.camera.height], **_lens(config.camera))
    back = T[:3, :3] @ np.array([0.0, 0.0, -0.03]) + T[:3, 3]  # camera body, behind the optical centre
    flange.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.03, 0.02, 0.028], pos=back, quat=quat(T[:3, :3]),
                    rgba=[0.15, 0.15, 0.17, 1], group=1, contype=0, conaffinity=0)
    laser = T[:3, :3] @ np.array([config.laser.baseline_m, 0.0, -0.03]) + T[:3, 3]
    flange.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.008, 0.028], pos=laser,
                    quat=quat(T[:3, :3]), rgba=[0.6, 0.1, 0.1, 1], group=1, contype=0, conaffinity=0)
    if config.scene.torch:
        add_torch(spec, flange, config)
    spot = spec.worldbody.add_body(name=SPOT_BODY, mocap=True, pos=[0, 0, -1])
    for j, (radius, level) in enumerate(zip(*spot_rings(config.laser.spot_radius_m), strict=True)):
        spot.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[radius, RING_HALF_THICKNESS_M, 0],
                      pos=[0, 0, j * RING_STEP_M], rgba=[level * c for c in SPOT_RGB] + [1.0],
                      material="laser_spot", group=2, contype=0, conaffinity=0)


def _add_part(spec: mujoco.MjSpec, config: CellConfig) -> None:
    T, scene = config.part.T_world_part, config.scene
    part = mujoco.MjSpec.from_file(str(part_model_path()))
    dress_plates(part, scene, config.part.plate_size)
    if config.part.seam_sag_m > 0:
        bend_plates(part, PLATES, config.part.seam_sag_m, plate_length(part))
    add_tack_welds(part, scene)
    add_marker_lines(part, scene)
    frame = spec.worldbody.add_frame(pos=T[:3, 3], quat=quat(T[:3, :3]))
    spec.attach(part, prefix=PART_PREFIX, frame=frame)
    height = T[2, 3] - scene.plate_thickness  # [m] from the floor to the underside of the floor plate
    upright = T[2, 2] > 0.999
    if upright and scene.table and height > 0.01:
        add_table(spec, T, scene)
    elif upright and height > 0.01:
        centre = T[:3, :3] @ np.array([0.197, 0.197, 0.0]) + [T[0, 3], T[1, 3], height / 2]
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.17, 0.17, height / 2], pos=centre,
                                quat=quat(T[:3, :3]), material="fixture", group=0)


def _add_environment(spec: mujoco.MjSpec, config: CellConfig) -> None:
    spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                     rgb1=[0.32, 0.33, 0.35], rgb2=[0.28, 0.29, 0.31], width=256, height=256)
    floor = spec.add_material(name="floor", texrepeat=[8, 8], specular=0.0, shininess=0.0)
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    spec.add_material(name="fixture", rgba=[0.35, 0.30, 0.22, 1], specular=0.0)
    spec.add_material(name="laser_spot", rgba=[*SPOT_RGB, 1.0], emission=1.0, specular=0.0, shininess=0.0)
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2.5, 2.5, 0.05], material="floor",
                            group=0)
    _add_lights(spec, config)
    if config.scene.clutter:
        add_clutter(spec, config.part.T_world_part, config.scene)
    if config.scene.hall:
        add_hall(spec, config.scene)
    T = look_at([0.2, -1.25, 1.05], [0.3, 1.5, -0.85], [0, 0, 1])
    spec.worldbody.add_camera(name=OVERVIEW_CAMERA, pos=T[:3, 3], quat=quat(T[:3, :3] @ CV_FROM_MJ),
                              fovy=45.0)


def _add_lights(spec: mujoco.MjSpec, config: CellConfig) -> None:
    """The key and fill lights of the clean cell, or the shop's work lamps aimed at the junction.

    No light casts shadows: the arm's and the walls' shadows would draw edges on the plates that are not seams.
    The quality profile's shadow flag takes effect for lights added with castshadow."""
    if config.scene.lamps:
        add_lamps(spec, config.part.T_world_part[:3, 3])
        return
    spec.worldbody.add_light(name="key", pos=[0.2, -0.6, 2.2], dir=[0.15, 0.45, -1.0], castshadow=False,
                             diffuse=[0.6, 0.6, 0.6], specular=[0, 0, 0])
    spec.worldbody.add_light(name="fill", pos=[1.5, 1.5, 2.0], dir=[-0.6, -0.6, -1.0], castshadow=False,
                             diffuse=[0.25, 0.25, 0.25], specular=[0, 0, 0])


def _add_actuators(spec: mujoco.MjSpec, model: mujoco.MjModel, config: CellConfig) -> None:
    """Per arm joint, a velocity servo τ = kv (q̇* − q̇) with kv = M_ii / τ_servo (M_ii the joint's inertia at
    q = 0, gravity compensated by ``gravcomp``): each joint follows a step of q̇* as a first-order lag of time
    constant τ_servo, never faster than commanded, within the URDF's torque limits (unlimited where the URDF
    gives none)."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    inertia = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, inertia)
    prefix = robot_prefix(config)
    for name, effort in zip(config.rig.joints, config.rig.chain.effort, strict=True):
        dof = int(model.joint(prefix + name).dofadr[0])
        servo = spec.add_actuator(name=f"servo_{name}", target=prefix + name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        servo.set_to_velocity(kv=inertia[dof, dof] / SERVO_TIME_CONSTANT)
        if np.isfinite(effort):  # [N m] the URDF's effort limit
            servo.forcelimited, servo.forcerange = mujoco.mjtLimited.mjLIMITED_TRUE, [-effort, effort]


def build_spec(config: CellConfig) -> mujoco.MjSpec:
    """The cell's specification (not yet compiled) for ``config``."""
    spec = mujoco.MjSpec()
    spec.modelname = "welding_cell"
    spec.option.timestep = config.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    spec.visual.global_.offwidth, spec.visual.global_.offheight = config.offscreen
    spec.visual.map.znear = 0.005
    spec.visual.headlight.ambient = [0.25, 0.25, 0.25]
    spec.visual.headlight.diffuse = [0.35, 0.35, 0.35]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]
    _add_environment(spec, config)
    _add_robot(spec, config)
    _add_tools(spec, config)
    _add_part(spec, config)
    if config.board is not None:  # the calibration target (vs-lines calibrate)
        T = config.board.T_world_board
        add_board(spec, spec.worldbody.add_frame(pos=T[:3, 3], quat=quat(T[:3, :3])), config.board)
    _add_actuators(spec, spec.compile(), config)
    return spec


def build_model(config: CellConfig) -> mujoco.MjModel:
    """The compiled cell."""
    return build_spec(config).compile()


def laser_in_camera(config: CellConfig) -> tuple[Array, Array]:
    """The laser's origin [m] and unit direction in the camera frame (computer-vision axes)."""
    return laser_beam(config.laser.baseline_m, config.laser.tilt_deg)
