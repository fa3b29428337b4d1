"""The scenario read once, at the top, into the plain values each plant and the loop take: the kinematic
setup, the cell's description and its loop settings, the replay's settings, the stop rule's overrides and the
accuracy asked for. Nothing below the runner reads a :class:`~vs_lines.config.scenario.Scenario`; each value
here comes from its one declaration (:data:`vs_lines.config.scenario.SCHEMA`), errors naming the file and key.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from vs_lines import settings
from vs_lines.config.scenario import Scenario
from vs_lines.control.laws import LawContext, LawSpec
from vs_lines.geometry.distortion import render_margin
from vs_lines.geometry.se3 import so3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.loop.accuracy import Requirement
from vs_lines.loop.floor import StopOverrides
from vs_lines.model.arm import ARMS, ArmRig, pose
from vs_lines.model.part import orthogonal_trihedron
from vs_lines.plants.cell_loop import CellLoopConfig
from vs_lines.plants.kinematic_run import KinematicSetup

if TYPE_CHECKING:  # the cell imports MuJoCo, the replay OpenCV: only the functions that build them load them
    from vs_lines.cell.config import CellConfig
    from vs_lines.plants.replay import ReplaySettings


def kinematic_setup(scenario: Scenario, activation: str | None = None, max_steps: int | None = None,
                    controller: str | LawSpec = "plucker") -> KinematicSetup:
    """The ideal-camera simulator's setup, with optional overrides from the command line."""
    c, cam, las, run = (scenario.values[k] for k in ("control", "camera", "laser", "run"))
    laser = scenario.build("laser", LaserPointer.mounted, las["baseline"], las["tilt_deg"],
                           keys={"baseline_m": "[laser] baseline"}) if las["enabled"] else None
    camera = scenario.build("camera", IdealCamera, cam["fovy"], cam["width"], cam["height"], cam["unbounded"],
                            cam["min_visible_fraction"], scenario.pinhole(), keys={"fovy_deg": "[camera] fovy"})
    return scenario.build(
        "", KinematicSetup, lines=orthogonal_trihedron(scenario.values["part"]["plate_size"]), camera=camera,
        laser=laser, gains=scenario.gains(), schedule=scenario.schedule(activation),
        translation_law=c["translation_law"], controller=controller, baseline=scenario.baseline(), dt=run["dt"],
        max_steps=max_steps if max_steps is not None else run["max_steps"], overrides=stop_overrides(scenario),
        settle_steps=run["settle_steps"], feature_filter=c["feature_filter"], requirement=requirement(scenario))


def requirement(scenario: Scenario) -> Requirement:
    """The accuracy a run must state before it may end converged ([control] required_accuracy_mm, _deg)."""
    c = scenario.values["control"]
    mm, deg = c["required_accuracy_mm"], c["required_accuracy_deg"]
    return Requirement(None if mm is None else 1e-3 * mm, deg)


def stop_overrides(scenario: Scenario) -> StopOverrides:
    """The tolerances and latches the scenario sets itself (None where the noise floor sets them)."""
    c, run = scenario.values["control"], scenario.values["run"]
    return StopOverrides(run["tol_orientation"], run["tol_image"], run["tol_laser_px"], c["translation_threshold"],
                         c["depth_threshold"])


def cell_config(scenario: Scenario, driving: Literal["physics", "kinematic"] | None = None) -> CellConfig:
    """The MuJoCo cell: the scenario's camera, laser, [scene] and [part] pose, and the arm rig."""
    from vs_lines.cell.config import CameraConfig, CellConfig, LaserConfig, PartConfig  # MuJoCo: cell only

    cam, las, cell, part_values = (scenario.values[k] for k in ("camera", "laser", "cell", "part"))
    camera = scenario.build("camera", CameraConfig, cam["fovy"], cam["width"], cam["height"], scenario.pinhole(),
                            keys={"fovy_deg": "[camera] fovy"})
    laser = scenario.build("laser", LaserConfig, baseline_m=las["baseline"], tilt_deg=las["tilt_deg"],
                           keys={"baseline_m": "[laser] baseline"})
    width, height = cam["width"], cam["height"]  # a distorting lens samples a wider ideal render
    mx, my = render_margin(scenario.imaging().distortion, camera.K, width, height)
    placed: dict[str, Any] = {k: np.array(v) for k, v in part_values.items()
                              if k in ("position", "rotation_vector") and v is not None}
    part = scenario.build("part", PartConfig, **placed, seam_sag_m=part_values["seam_sag_mm"] / 1e3,
                          plate_size=part_values["plate_size"], keys={"seam_sag_m": "[part] seam_sag_mm"})
    return scenario.build("cell", CellConfig, camera=camera, laser=laser, driving=driving or cell["driving"],
                          part=part, scene=scenario.scene(), rig=arm_rig(scenario, part.T_world_part),
                          offscreen=(max(640, width + 2 * mx), max(480, height + 2 * my)))


def arm_rig(scenario: Scenario, T_world_part: Array) -> ArmRig:
    """The [robot] arm standing where the scenario puts it (default: :func:`vs_lines.cell.placed_base` for
    the part at ``T_world_part``)."""
    from vs_lines.cell.config import placed_base  # MuJoCo: cell only

    robot = scenario.values["robot"]
    position = robot["base_position"]
    base = scenario.build("robot", pose, (0.0, 0.0, 0.0) if position is None else position,
                          so3_exp(np.asarray(robot["base_rotation_vector"], dtype=float)))
    speeds = () if robot["velocity_limit"] is None else robot["velocity_limit"]
    model = robot["model"] if robot["model"] in ARMS else str(scenario.relative_path(robot["model"]))
    rig = scenario.build("robot", ArmRig, T_world_base=base, model=model, flange_frame=robot["flange_frame"],
                         velocity_limit=speeds)
    rig = dataclasses.replace(rig, T_flange_camera=scenario.mount(rig.default_mount()))
    if position is None:
        rig = dataclasses.replace(rig, T_world_base=placed_base(rig, T_world_part))
    return rig


def cell_loop(scenario: Scenario, activation: str | None = None, max_steps: int | None = None,
              render: settings.Profile | None = None, controller: str | LawSpec = "plucker", seed: int = 0,
              render_ahead: bool | None = None) -> CellLoopConfig:
    """The closed loop's settings in the cell, with optional overrides from the command line."""
    cell, run = (scenario.values[k] for k in ("cell", "run"))
    return CellLoopConfig(
        gains=scenario.gains(), schedule=scenario.schedule(activation), controller=controller,
        baseline=scenario.baseline(), dt=run["dt"],
        max_steps=max_steps if max_steps is not None else cell["max_steps"], overrides=stop_overrides(scenario),
        settle_steps=run["settle_steps"], profile=render or cell["render"],
        render_ahead=cell["render_ahead"] if render_ahead is None else render_ahead,
        imaging=scenario.imaging(seed), lost_cycles=cell["lost_cycles"], calibration=scenario.calibration(),
        feature_filter=scenario.values["control"]["feature_filter"], requirement=requirement(scenario),
    )


def replay_settings(scenario: Scenario) -> ReplaySettings:
    """The plain values a replay takes: the camera ([camera] calibration, else the [camera] keys), the laser
    mount, the part's size, the taught pose, the law's gains, the schedule, the stop rule's overrides, dt."""
    from vs_lines.plants.replay import Camera, ReplaySettings  # OpenCV: the replay only

    setup = kinematic_setup(scenario)
    given = scenario.calibration()
    if given is not None:
        camera = Camera.of(given, "[camera] calibration")
    else:
        ideal = setup.camera
        camera = Camera(ideal.K, tuple(scenario.values["camera"]["distortion"] or (0.0,) * 5), ideal.width,
                        ideal.height, "[camera]")
    laser = scenario.values["laser"]
    return ReplaySettings(scenario.name, camera, (laser["baseline"], laser["tilt_deg"]) if laser["enabled"] else None,
                          float(scenario.values["part"]["plate_size"]), scenario.desired_pose(),
                          LawContext(setup.gains, setup.baseline, 1.0), scenario.schedule(),
                          stop_overrides(scenario), float(scenario.values["run"]["dt"]))
