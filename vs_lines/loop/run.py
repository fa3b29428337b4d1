"""The runner: one entry, :func:`run`, for every plant — teach → servo → stop rule and stated accuracy →
summary → recording — and the plain values it is asked with (:class:`RunRequest`) and answers
(:class:`RunOutcome`).

The plant registry (:mod:`vs_lines.plants`) names, for each plant, the module that runs it (its ``runner``):
``vs_lines.loop.run_kinematic``, ``run_cell``, ``run_replay``. Each exposes ``run(scenario, request) ->
RunOutcome``, reads the scenario once into plain values (:mod:`vs_lines.loop.setups`) and hands them to its
plant; nothing below reads the scenario. Adding a plant is its module and its registry entry.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple, Protocol

import numpy as np

from vs_lines.config.scenario import Scenario
from vs_lines.control.laws import LAWS, LawSpec, law_spec
from vs_lines.errors import ScenarioError
from vs_lines.geometry.calibration import CameraCalibration
from vs_lines.geometry.vectors import Array
from vs_lines.interrupt import raise_pending, signal_name
from vs_lines.io.progress import Phase
from vs_lines.kinematic.teach import TEACH_STEPS_M
from vs_lines.loop.summary import build_summary, final_errors
from vs_lines.plants import KINEMATIC, MUJOCO, check_serves, choices, default
from vs_lines.record.viewing import Viewing
from vs_lines.settings import Profile

#: The plants ``run`` takes (the registry's, :mod:`vs_lines.plants`), its default first.
SIMULATORS = choices("run")
#: The teaching motion along u̲_l the summary reports the spot's spread over [m].
TEACHING_MOTION_M = float(np.ptp(TEACH_STEPS_M))
#: The laws ``--controller`` offers (registered by :mod:`vs_lines.control.laws`).
CONTROLLERS = tuple(LAWS)


@dataclass(frozen=True)
class Frames:
    """Recorded frames to run on (a plant without an actuator): ``source`` (a folder of images, a video, a
    vs-lines ``.rrd``, a ROS 2 bag), its image ``topic`` in a bag, the ``taught`` frame (None: the one an
    ``.rrd`` carries, else the first), the camera's ``calibration`` (None: the ``.rrd``'s or the scenario's),
    and where each frame's results line goes (``results``, JSON lines; None: nowhere)."""

    source: Path
    taught: Path | None = None
    calibration: CameraCalibration | None = None
    topic: str | None = None
    results: Path | None = None


@dataclass(frozen=True)
class RunRequest:
    """What a run is asked, besides its scenario and plant: the law (a registered name or a
    :func:`~vs_lines.control.laws.law_spec`), the command line's overrides (None: the scenario's), the seed of
    the camera's noise, where the recording goes (a ``.rrd`` path or a live viewer), who hears each phase and
    its counts, and the recorded frames of a plant that has no actuator."""

    controller: str | LawSpec = "plucker"
    activation: str | None = None
    max_steps: int | None = None
    seed: int = 0
    render: Profile | None = None
    record: Path | Viewing | None = None
    progress: Callable[[int, int | None], None] | None = None
    on_phase: Callable[[Phase], None] | None = None
    frames: Frames | None = None


class RunOutcome(NamedTuple):
    """What a run gives back, for every plant: the summary (JSON-ready, docs/architecture.md), the plant's own
    result (a kinematic ``SimulationResult``, a cell ``CellRun``, a ``Replay``), the plain settings it ran with
    (``KinematicSetup``, ``CellLoopConfig``, ``ReplaySettings``) and the taught pose T_part_camera* (4, 4)."""

    summary: dict[str, Any]
    result: Any
    setup: Any
    T_part_desired: Array


class PlantRunner(Protocol):
    """A plant's runner module (the registry's ``runner``)."""

    def run(self, scenario: Scenario, request: RunRequest) -> RunOutcome: ...


def run(scenario: Scenario, plant: str | None = None, request: RunRequest | None = None,
        command: str = "run") -> RunOutcome:
    """Run ``scenario`` on ``plant`` (default: ``command``'s, from the registry) as ``request`` asks.

    Raises:
        ScenarioError: an unknown plant, or one ``command`` does not take (with the registry's reason).
    """
    entry = check_serves(plant or default(command), command)
    runner: PlantRunner = importlib.import_module(entry.runner)  # type: ignore[assignment]
    return runner.run(scenario, request or RunRequest())


def run_scenario(
    scenario: Scenario,
    sim: str = KINEMATIC,
    controller: str | LawSpec = "plucker",
    activation: str | None = None,
    max_steps: int | None = None,
    seed: int = 0,
    progress: Callable[[int, int | None], None] | None = None,
) -> RunOutcome:
    """:func:`run` on a batched plant (the kinematic one) with these overrides; its ``result`` is the
    ``SimulationResult``.

    Raises:
        ScenarioError: an unknown plant or controller, a plant ``run`` does not take, or one not batched (use
            :func:`run_in_cell` for the cell).
    """
    if not check_serves(sim, "run").batched:
        batched = ", ".join(choices("run", batched=True))
        raise ScenarioError(f"--sim {sim!r}: run_scenario runs the batched simulator (--sim {batched}); use "
                            "run_in_cell for the cell")
    return run(scenario, sim, RunRequest(controller, activation, max_steps, seed, progress=progress))


def run_in_cell(
    scenario: Scenario,
    activation: str | None = None,
    max_steps: int | None = None,
    render: Profile | None = None,
    seed: int = 0,
    record: Path | Viewing | None = None,
    progress: Callable[[int, int | None], None] | None = None,
    controller: str | LawSpec = "plucker",
    on_phase: Callable[[Phase], None] | None = None,
) -> dict[str, Any]:
    """:func:`run` in the MuJoCo cell from rendered images; the summary (docs/architecture.md). ``record`` is a
    .rrd path or a live viewer; ``on_phase`` hears each phase start, ``progress`` its counts."""
    return run(scenario, MUJOCO, RunRequest(controller, activation, max_steps, seed, render, record, progress,
                                            on_phase)).summary


def interrupted_summary(scenario: Scenario, plant: str, request: RunRequest, phase: str) -> dict[str, Any]:
    """The summary of a run interrupted before its first servo cycle (while ``phase``): status interrupted,
    no figures (NaN errors, 0 steps), the signal named."""
    activation = request.activation or scenario.values["control"]["activation"]
    message = f"interrupted ({signal_name()}) before the first servo cycle (while {phase})"
    return build_summary(scenario.name, plant, law_spec(request.controller).name, activation, request.seed,
                         "interrupted", 0, 0.0, final_errors(*[float("nan")] * 5), {}, 0, message=message)


def phases(on_phase: Callable[[Phase], None] | None) -> Callable[[Phase], None]:
    """What starts each phase of a run: a signal whose exception was dropped in a finaliser during the last
    phase interrupts here (:func:`vs_lines.interrupt.raise_pending`), then ``on_phase`` (if any) hears it."""

    def enter(phase: Phase) -> None:
        raise_pending()
        if on_phase is not None:
            on_phase(phase)

    return enter

