"""The kinematic plant's runner (the registry's ``runner`` for ``kinematic``): teach at the taught pose, servo
the ideal camera, summarise, and record the run when asked (after the summary is built: a failed recording
carries it, :class:`~vs_lines.errors.RecordingError`)."""

from __future__ import annotations

import math

from vs_lines.config.scenario import Scenario
from vs_lines.control.laws import law_spec
from vs_lines.errors import RecordingError
from vs_lines.io.progress import SERVOING
from vs_lines.loop.accuracy import accuracy_block
from vs_lines.loop.run import TEACHING_MOTION_M, RunOutcome, RunRequest, phases
from vs_lines.loop.setups import kinematic_setup
from vs_lines.loop.summary import build_summary, camera_summary, final_errors, laser_summary, stop_rule_summary
from vs_lines.plants import KINEMATIC
from vs_lines.plants.kinematic_run import simulate


def run(scenario: Scenario, request: RunRequest) -> RunOutcome:
    """Servo ``scenario`` with the ideal camera as ``request`` asks; the outcome's result is the
    ``SimulationResult`` (one run)."""
    scenario.check_plant(KINEMATIC)
    law = law_spec(request.controller)
    setup = kinematic_setup(scenario, activation=request.activation, max_steps=request.max_steps,
                            controller=request.controller)
    desired = scenario.desired_pose()
    phases(request.on_phase)(SERVOING)
    result = simulate(setup, desired, scenario.initial_pose(), progress=request.progress)
    errors = result.errors
    final = final_errors(float(errors.orientation[0]), float(errors.image[0]), float(errors.laser_px[0]),
                         float(result.translation_error_m[0]), float(result.rotation_error_rad[0]))
    summary = build_summary(scenario.name, KINEMATIC, law.name, setup.schedule.mode.value, request.seed,
                            str(result.status[0]), int(result.steps[0]), setup.dt, final, result.timing_ms,
                            int(result.lines_lost[0]), message=str(result.message[0]),
                            **stop_rule_summary(law, result.floor, result.tolerances, result.schedule),
                            **laser_summary(result.teaching.k if result.teaching.laser_line is not None else math.nan,
                                            TEACHING_MOTION_M, setup.feature_filter),
                            accuracy=accuracy_block(result.accuracy, 0, str(result.message[0]), free=law.free),
                            camera=camera_summary(setup.camera.K, setup.camera.width, setup.camera.height))
    outcome = RunOutcome(summary, result, setup, desired)
    if request.record is not None:
        from vs_lines.plants.kinematic_recording import record_kinematic_run  # imports rerun: only when recording

        try:
            record_kinematic_run(request.record, setup, result, desired)
        except RecordingError as error:  # the summary is still the caller's to write
            error.summary = summary
            raise
    return outcome
