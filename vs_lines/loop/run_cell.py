"""The cell plant's runner (the registry's ``runner`` for ``mujoco``): build the cell, teach the taught pose
from its rendered images, servo the arm from the initial pose, summarise; the recording streams as it runs
(a failed one carries the summary, :class:`~vs_lines.errors.RecordingError`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vs_lines.config.scenario import Scenario
from vs_lines.control.laws import law_spec
from vs_lines.errors import RecordingError
from vs_lines.io.progress import BUILDING, SERVOING, TEACHING, Phase
from vs_lines.loop.accuracy import accuracy_block
from vs_lines.loop.run import TEACHING_MOTION_M, RunOutcome, RunRequest, phases
from vs_lines.loop.setups import cell_config, cell_loop
from vs_lines.loop.summary import build_summary, camera_summary, final_errors, laser_summary, stop_rule_summary
from vs_lines.plants import MUJOCO
from vs_lines.plants.cell_loop import CellLoopConfig
from vs_lines.record.viewing import Viewing


def run(scenario: Scenario, request: RunRequest) -> RunOutcome:
    """Servo ``scenario`` in the MuJoCo cell as ``request`` asks; the outcome's result is the ``CellRun``."""
    scenario.check_plant(MUJOCO)
    law = law_spec(request.controller)
    loop = cell_loop(scenario, request.activation, request.max_steps, request.render, law, request.seed)
    try:
        ran = teach_and_servo(scenario, loop, record=request.record, progress=request.progress,
                              on_phase=request.on_phase)
    except RecordingError as error:  # the run ended, its recording failed: the summary is still the caller's
        error.summary = cell_summary(scenario, loop, error.run) if error.run is not None else None
        raise
    return RunOutcome(cell_summary(scenario, loop, ran), ran, loop, scenario.desired_pose())


def cell_summary(scenario: Scenario, loop: CellLoopConfig, run: Any) -> dict[str, Any]:
    """The summary (docs/architecture.md) of a cell run (a ``CellRun``) with the loop settings ``loop``."""
    law = law_spec(loop.controller)
    result = run.result
    errors = result.errors
    camera = run.config.camera
    final = final_errors(float(errors.orientation), float(errors.image), float(errors.laser_px),
                         result.translation_error_m, result.rotation_error_rad, result.tcp_translation_error_m)
    accuracy = accuracy_block(result.accuracy, 0, result.message, tcp=True, free=law.free)
    schedule = dataclasses.replace(loop.schedule, translation_threshold=result.thresholds[0],
                                   depth_threshold=result.thresholds[1])
    return build_summary(scenario.name, MUJOCO, law.name, loop.schedule.mode.value, loop.imaging.seed,
                         result.status, result.steps, loop.dt, final, result.timing_ms, result.lines_lost,
                         render=loop.profile, render_ahead=loop.render_ahead, max_abs_omega_rad_s=result.max_abs_omega,
                         orientation_predicted_cycles=result.orientation_held, lost_cycles=result.lost_cycles,
                         laser_missing_cycles=result.laser_missing_cycles, message=result.message,
                         imaging=loop.imaging.as_dict(),
                         scene=run.config.scene.preset, robot=run.config.rig.name,
                         camera=camera_summary(camera.K, camera.width, camera.height, _calibration_file(scenario),
                                               loop.calibration),
                         **stop_rule_summary(law, run.teaching.floor, result.tolerances, schedule),
                         **laser_summary(run.teaching.k, TEACHING_MOTION_M, loop.feature_filter),
                         accuracy=accuracy)


def _calibration_file(scenario: Scenario) -> str | None:
    """The [camera] calibration file's path, as the run read it (None: none given)."""
    path = scenario.input_files().get("[camera] calibration")
    return None if path is None else str(path)


def teach_and_servo(
    scenario: Scenario,
    loop: CellLoopConfig,
    on_step: Callable[[Any], None] | None = None,
    record: Path | Viewing | None = None,
    progress: Callable[[int, int], None] | None = None,
    on_phase: Callable[[Phase], None] | None = None,
) -> Any:
    """Build the cell, teach the scenario's desired pose, servo from its initial pose; ``on_step`` sees every
    cycle, ``record`` sends them to a rerun file or viewer; ``on_phase`` hears each phase (building, teaching,
    servoing) start and ``progress`` counts its frames or cycles. Returns the loop's ``CellRun`` (result,
    teaching, config)."""
    from vs_lines.plants import cell_run  # MuJoCo, Pinocchio and OpenCV: only for this simulator
    from vs_lines.plants.cell_recording import CellRecorder

    phase = phases(on_phase)
    config = cell_config(scenario)
    phase(BUILDING)
    session = cell_run.open_session(config, loop.profile, loop.imaging, loop.calibration, loop.render_ahead)
    recorder, failed = None, None
    try:
        T_world_part = config.part.T_world_part
        phase(TEACHING)
        teaching = cell_run.teach(session, T_world_part @ scenario.desired_pose(), progress=progress)
        recorder = CellRecorder(record, session, teaching) if record is not None else None
        observers = [f for f in (recorder, on_step) if f is not None]

        def observe_step(step: cell_run.CellStep) -> None:
            for observer in observers:
                observer(step)

        phase(SERVOING)
        result = cell_run.servo(session, loop, teaching, T_world_part @ scenario.initial_pose(),
                                T_part_desired=scenario.desired_pose(),
                                on_step=observe_step if observers else None, progress=progress)
    finally:
        failed = _close(recorder)
        session.renderer.close()
    run = cell_run.CellRun(result, teaching, config)
    if failed is not None:
        failed.run = run
        raise failed
    return run


def _close(recorder: Any) -> RecordingError | None:
    """Close the run's recorder (if any); a recording that failed is returned, to be raised once the run's
    result is safe."""
    try:
        if recorder is not None:
            recorder.close()
    except RecordingError as error:
        return error
    return None
