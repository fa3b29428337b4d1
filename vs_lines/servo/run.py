"""Run one scenario and summarise it (ARCHITECTURE.md's summary JSON)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

from vs_lines.errors import ScenarioError
from vs_lines.geometry.vectors import Array
from vs_lines.kinematic.controllers import CONTROLLERS
from vs_lines.kinematic.simulator import KinematicSetup, SimulationResult, simulate
from vs_lines.servo.scenario import Scenario
from vs_lines.servo.summary import final_errors

SIMULATORS = ("kinematic", "mujoco")


class RunOutcome(NamedTuple):
    """The summary (JSON-ready), the simulator's full result and what it ran."""

    summary: dict[str, Any]
    result: SimulationResult
    setup: KinematicSetup
    T_part_desired: Array


def run_scenario(
    scenario: Scenario,
    sim: str = "kinematic",
    controller: str = "plucker",
    activation: str | None = None,
    max_steps: int | None = None,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> RunOutcome:
    """Servo ``scenario`` in the chosen simulator and return its summary.

    Raises:
        ScenarioError: an unknown simulator or controller, or one not available yet.
    """
    if sim not in SIMULATORS:
        raise ScenarioError(f"--sim {sim!r}: choose one of {', '.join(SIMULATORS)}")
    if sim == "mujoco":
        raise ScenarioError("--sim mujoco: the MuJoCo welding cell's closed loop is not available yet; "
                            "use --sim kinematic")
    if controller not in CONTROLLERS:
        raise ScenarioError(f"--controller {controller!r}: available: {', '.join(CONTROLLERS)}")
    setup = scenario.kinematic_setup(activation=activation, max_steps=max_steps, controller=controller)
    desired = scenario.desired_pose()
    result = simulate(setup, desired, scenario.initial_pose(), progress=progress)
    summary = _summary(scenario, sim, controller, setup.schedule.mode.value, seed, setup.dt, result)
    return RunOutcome(summary, result, setup, desired)


def _summary(scenario: Scenario, sim: str, controller: str, activation: str, seed: int, dt: float,
             result: SimulationResult) -> dict[str, Any]:
    status = str(result.status[0])
    steps = int(result.steps[0])
    timing: dict[str, float | None] = dict.fromkeys(("render", "vision", "control", "robot", "physics", "cycle"))
    timing.update({key: round(value, 4) for key, value in result.timing_ms.items()})
    return {
        "scenario": scenario.name,
        "sim": sim,
        "controller": controller,
        "activation": activation,
        "seed": seed,
        "status": status,
        "converged": status == "converged",
        "steps": steps,
        "sim_time_s": round(steps * dt, 6),
        "final": final_errors(
            float(result.errors.orientation[0]), float(result.errors.image[0]), float(result.errors.laser_px[0]),
            float(result.translation_error_m[0]), float(result.rotation_error_rad[0]),
        ),
        "timing_ms": timing,
        "lines_lost": int(result.lines_lost[0]),
    }
