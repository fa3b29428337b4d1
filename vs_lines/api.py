"""The flat Python API: ``import vs_lines as vsl``.

One call per command, each returning a :class:`Result` whose :meth:`~Result.to_dict` is that command's JSON
summary (docs/cli.md) and whose :attr:`~Result.status` is a :class:`Status`, the one type of every status a
summary reports::

    import vs_lines as vsl

    scenario = vsl.Scenario.load("translation").replace(scene="shop", imaging="industrial")
    result = vsl.run(scenario, plant=vsl.KINEMATIC, law="plucker")  # the plant's name as --sim spells it
    result.status is vsl.Status.CONVERGED, result.to_dict()["accuracy"]

The deeper modules (:mod:`vs_lines.loop.run`, :mod:`vs_lines.studies.sweep`, ...) stay available for what this
front does not expose (a session taught once and servoed from several starts, your own law as a function).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

from vs_lines.config.scenario import Scenario
from vs_lines.control.laws import LawSpec
from vs_lines.loop.loop import Status as LoopStatus
from vs_lines.plants import KINEMATIC, MUJOCO
from vs_lines.record.viewing import Viewing
from vs_lines.settings import Profile
from vs_lines.status import NOT_WELDED, TRACKED, WELDED

__all__ = ["KINEMATIC", "MUJOCO", "Result", "Scenario", "Status", "load", "run", "sweep", "track", "weld"]

#: Every status a summary reports, one type: how a servo run ended (the loop's), how a replay ended
#: (``tracked``, or ``lost_features`` when no frame was), and how a weld's seam ended (``welded``,
#: ``not_welded``, or the status of the servo that stopped it).
class Status(StrEnum):
    """How a command ended: a servo run (``run``, a weld's reach), a replay (``track``) or a weld's seam."""

    CONVERGED = LoopStatus.CONVERGED.value
    MAX_STEPS = LoopStatus.MAX_STEPS.value
    LOST_FEATURES = LoopStatus.LOST_FEATURES.value
    DIVERGED = LoopStatus.DIVERGED.value
    UNREACHABLE = LoopStatus.UNREACHABLE.value
    INTERRUPTED = LoopStatus.INTERRUPTED.value
    ACCURACY_NOT_REACHED = LoopStatus.ACCURACY_NOT_REACHED.value
    AMBIGUOUS_VIEW = LoopStatus.AMBIGUOUS_VIEW.value
    TRACKED = TRACKED
    WELDED = WELDED
    NOT_WELDED = NOT_WELDED


@dataclass(frozen=True)
class Result:
    """What a command gives back: its JSON ``summary`` and the plant's or study's own result (``outcome``:
    a ``SimulationResult``, a ``CellRun``, a ``Replay``, a ``WeldRun``; None for a sweep)."""

    summary: dict[str, Any]
    outcome: Any = None

    @property
    def status(self) -> Status | None:
        """The summary's status (None for a sweep, whose summary counts its runs' instead)."""
        value = self.summary.get("status")
        return None if value is None else Status(value)

    def to_dict(self) -> dict[str, Any]:
        """The command's JSON summary (a copy), as `vs-lines COMMAND` prints it."""
        return copy.deepcopy(self.summary)


def load(name_or_path: str | Path) -> Scenario:
    """A built-in scenario by name or a TOML file (:meth:`Scenario.load`)."""
    return Scenario.load(name_or_path)


def run(scenario: Scenario, plant: str | None = None, law: str | LawSpec = "plucker", *,
        activation: str | None = None, max_steps: int | None = None, seed: int = 0, render: Profile | None = None,
        record: Path | Viewing | None = None, progress: Callable[[int, int | None], None] | None = None) -> Result:
    """`vs-lines run`: servo ``scenario`` on ``plant`` (:data:`MUJOCO`, the cell, the default as on the command
    line, or :data:`KINEMATIC`, the ideal camera) with ``law`` (a registered name or a ``law_spec``);
    ``record`` is a .rrd path or a live
    :class:`~vs_lines.record.viewing.Viewing` (None: no recording)."""
    from vs_lines.loop.run import RunRequest
    from vs_lines.loop.run import run as run_plant

    request = RunRequest(law, activation, max_steps, seed, render, record, progress)
    outcome = run_plant(scenario, plant, request)
    return Result(outcome.summary, outcome.result)


def weld(scenario: Scenario, law: str | LawSpec = "plucker", *, speed_mm_s: float = 10.0,
         seams: Sequence[str] = ("x", "y", "z"), playback: str = "vision",
         placement_error: tuple[float, float] = (0.0, 0.0), max_steps: int | None = None, seed: int = 0,
         render: Profile | None = None, record: Path | Viewing | None = None) -> Result:
    """`vs-lines weld`: reach the junction with ``law``, then weld ``seams`` at ``speed_mm_s`` from the images
    (``playback="vision"``) or play the nominal seams back (``"cad"``); ``placement_error`` (m, deg)
    moves the part where the robot is not told (``--placement-error``)."""
    from vs_lines.loop.run import RunRequest
    from vs_lines.studies.weld import WeldSettings, run_weld

    settings = WeldSettings(speed_m_s=speed_mm_s / 1e3, seams=tuple(seams), playback=playback,
                            part_offset=placement_error)
    outcome = run_weld(scenario, settings, RunRequest(law, max_steps=max_steps, seed=seed, render=render,
                                                      record=record))
    return Result(outcome.summary, outcome)


def sweep(scenario: Scenario, laws: Sequence[str] = ("plucker",), runs: int = 100, *, results: Path,
          plant: str = KINEMATIC, seed: int = 0, workers: int | None = None, max_translation_m: float = 0.3,
          max_rotation_deg: float = 60.0, min_rotation_deg: float = 0.0, condition: str = "nominal",
          imaging: str | None = None, placement_error: tuple[float, float] = (0.0, 0.0),
          progress: Callable[[int, int], None] | None = None) -> Result:
    """`vs-lines sweep`: ``runs`` seeded starts of each of ``laws`` on ``plant``, one JSON line each appended to
    ``results`` (resumable); the result's summary is the sweep's final line. In the cell (``plant=MUJOCO``),
    ``imaging`` replaces the camera preset and ``placement_error`` (m, deg) moves each run's part
    (``--placement-error``)."""
    from vs_lines.plants import plant as plant_entry
    from vs_lines.studies.sweep import SweepSpec, balanced_chunk
    from vs_lines.studies.sweep import sweep as run_sweep

    chunk = plant_entry(plant).sweep_batch or balanced_chunk(runs, workers or 1)
    spec = SweepSpec(scenario, tuple(laws), runs, seed, max_translation_m, max_rotation_deg, chunk=chunk,
                     sim=plant, condition=condition, imaging=imaging, min_rotation_deg=min_rotation_deg,
                     part_placement_error=placement_error)
    return Result(run_sweep(spec, Path(results), workers, progress=progress))


def track(scenario: Scenario, source: Path, law: str | LawSpec = "plucker", *, taught: Path | None = None,
          calibration: Path | None = None, topic: str | None = None, results: Path | None = None,
          record: Path | Viewing | None = None) -> Result:
    """`vs-lines track`: the vision and ``law`` on the recorded frames of ``source`` (a folder of images, a
    video, a ROS 2 bag or a vs-lines .rrd), taught from ``taught`` (default: its first frame), the camera from
    ``calibration`` (default: the scenario's); one line per frame to ``results`` where given."""
    from vs_lines.loop.run import Frames, RunRequest
    from vs_lines.loop.run import run as run_plant
    from vs_lines.vision.calibration_file import read_calibration

    camera = read_calibration(Path(calibration)) if calibration is not None else None
    frames = Frames(Path(source), taught, camera, topic, results)
    outcome = run_plant(scenario, None, RunRequest(law, record=record, frames=frames), command="track")
    return Result(outcome.summary, outcome.result)
