"""Run one scenario and summarise it (docs/architecture.md's summary JSON)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from vs_lines.config.scenario import Scenario
from vs_lines.control.laws import LAWS, LawSpec, law_spec
from vs_lines.errors import RecordingError, ScenarioError
from vs_lines.geometry.vectors import Array
from vs_lines.interrupt import raise_pending
from vs_lines.io.progress import BUILDING, SERVOING, TEACHING, Phase
from vs_lines.kinematic.teach import TEACH_STEPS_M
from vs_lines.loop.accuracy import accuracy_block
from vs_lines.loop.setups import cell_config, cell_loop, kinematic_setup
from vs_lines.loop.summary import build_summary, final_errors, laser_summary, stop_rule_summary
from vs_lines.plants import KINEMATIC, MUJOCO, check_serves, choices
from vs_lines.plants.cell_loop import CellLoopConfig
from vs_lines.plants.kinematic_run import KinematicSetup, SimulationResult, simulate
from vs_lines.record.viewing import Viewing
from vs_lines.settings import Profile

#: The plants ``run`` takes (the registry's, :mod:`vs_lines.plants`), its default first.
SIMULATORS = choices("run")
#: The teaching motion along u̲_l the summary reports the spot's spread over [m].
TEACHING_MOTION_M = float(np.ptp(TEACH_STEPS_M))
#: The laws ``--controller`` offers (registered by :mod:`vs_lines.control.laws`).
CONTROLLERS = tuple(LAWS)


class RunOutcome(NamedTuple):
    """The summary (JSON-ready), the simulator's full result and what it ran."""

    summary: dict[str, Any]
    result: SimulationResult
    setup: KinematicSetup
    T_part_desired: Array


def run_scenario(
    scenario: Scenario,
    sim: str = KINEMATIC,
    controller: str | LawSpec = "plucker",
    activation: str | None = None,
    max_steps: int | None = None,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> RunOutcome:
    """Servo ``scenario`` in the chosen simulator and return its summary.

    Raises:
        ScenarioError: an unknown plant or controller, a plant ``run`` does not take, or one not batched (use
            :func:`run_in_cell` for the cell).
    """
    if not check_serves(sim, "run").batched:
        batched = ", ".join(choices("run", batched=True))
        raise ScenarioError(f"--sim {sim!r}: run_scenario runs the batched simulator (--sim {batched}); use "
                            "run_in_cell for the cell")
    scenario.check_plant(sim)
    law = law_spec(controller)
    setup = kinematic_setup(scenario, activation=activation, max_steps=max_steps, controller=controller)
    desired = scenario.desired_pose()
    result = simulate(setup, desired, scenario.initial_pose(), progress=progress)
    errors = result.errors
    final = final_errors(float(errors.orientation[0]), float(errors.image[0]), float(errors.laser_px[0]),
                         float(result.translation_error_m[0]), float(result.rotation_error_rad[0]))
    summary = build_summary(scenario.name, sim, law.name, setup.schedule.mode.value, seed, str(result.status[0]),
                            int(result.steps[0]), setup.dt, final, result.timing_ms, int(result.lines_lost[0]),
                            message=str(result.message[0]),
                            **stop_rule_summary(law, result.floor, result.tolerances, result.schedule),
                            **laser_summary(result.teaching.k if result.teaching.laser_line is not None else math.nan,
                                            TEACHING_MOTION_M, setup.feature_filter),
                            accuracy=accuracy_block(result.accuracy, 0, str(result.message[0]), free=law.free))
    return RunOutcome(summary, result, setup, desired)


def run_in_cell(
    scenario: Scenario,
    activation: str | None = None,
    max_steps: int | None = None,
    render: Profile | None = None,
    seed: int = 0,
    record: Path | Viewing | None = None,
    progress: Callable[[int, int], None] | None = None,
    controller: str | LawSpec = "plucker",
    on_phase: Callable[[Phase], None] | None = None,
) -> dict[str, Any]:
    """Servo ``scenario`` in the MuJoCo cell from rendered images; return the summary (docs/architecture.md).
    ``record`` is a .rrd path or a live viewer; ``on_phase`` hears each phase start, ``progress`` its counts."""
    scenario.check_plant(MUJOCO)
    law = law_spec(controller)
    loop = cell_loop(scenario, activation, max_steps, render, law, seed)
    try:
        run = teach_and_servo(scenario, loop, record=record, progress=progress, on_phase=on_phase)
    except RecordingError as error:  # the run ended, its recording failed: the summary is still the caller's
        error.summary = cell_summary(scenario, loop, error.run) if error.run is not None else None
        raise
    return cell_summary(scenario, loop, run)


def cell_summary(scenario: Scenario, loop: CellLoopConfig, run: Any) -> dict[str, Any]:
    """The summary (docs/architecture.md) of a cell run (a ``CellRun``) with the loop settings ``loop``."""
    law = law_spec(loop.controller)
    result = run.result
    errors = result.errors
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
                         **stop_rule_summary(law, run.teaching.floor, result.tolerances, schedule),
                         **laser_summary(run.teaching.k, TEACHING_MOTION_M, loop.feature_filter),
                         accuracy=accuracy)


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

    phase = _phases(on_phase)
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


def _phases(on_phase: Callable[[Phase], None] | None) -> Callable[[Phase], None]:
    """What starts each phase: a signal whose exception was dropped in a finaliser during the last phase
    interrupts here (:func:`vs_lines.interrupt.raise_pending`), then ``on_phase`` (if any) hears it."""

    def enter(phase: Phase) -> None:
        raise_pending()
        if on_phase is not None:
            on_phase(phase)

    return enter
