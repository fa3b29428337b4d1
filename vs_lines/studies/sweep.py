"""Seeded Monte-Carlo sweeps: random initial poses around a scenario's taught pose, one or several control
laws, batched and parallel, results appended as JSON lines so that an interrupted sweep resumes.

Run ``i`` of seed ``S`` always draws the same initial pose (its generator is seeded with (S, i)), whatever the
chunking, the number of workers or the resumption: a translation uniform in the ball of radius
``max_translation`` [m] and a rotation of angle uniform in [``min_rotation_deg``, ``max_rotation_deg``] about
a uniform axis, both
in the desired camera frame, redrawn until the lines are in view and the camera is inside the trihedron's
octant (the paper's stability domain, §3.4). In the MuJoCo cell a start is also redrawn when the arm cannot
reach it from the taught configuration or when, there, the arm's own body hides part of the trihedron from
the camera (:mod:`vs_lines.plants.cell_starts`); each record counts those redraws (``rejected_starts``) and the
summary totals them.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from collections import Counter
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vs_lines.config.scenario import Scenario
from vs_lines.control.laws import LAWS
from vs_lines.errors import ScenarioError, VsLinesError
from vs_lines.geometry.se3 import make_pose, so3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.io import ResultsFile
from vs_lines.kinematic.observe import observe
from vs_lines.kinematic.sensors import LaserPointer
from vs_lines.loop.accuracy import accuracy_block
from vs_lines.loop.setups import cell_config, cell_loop, kinematic_setup, requirement
from vs_lines.model.imaging import Imaging
from vs_lines.plants import KINEMATIC, PlantEntry, check_serves, choices, plant
from vs_lines.plants.kinematic_run import KinematicSetup, simulate
from vs_lines.studies import pool
from vs_lines.studies.conditions import CONDITIONS, apply_condition
from vs_lines.validation import Spec, check_fields

MAX_DRAWS = 10_000  #: redraws per run before giving up on finding a start with the lines in view


#: Ranges of :class:`SweepSpec`'s numbers (the start's rotation: min ≤ max besides).
SWEEP_FIELDS = {
    "runs": Spec("int", low=1),
    "chunk": Spec("int", low=1),
    "max_translation_m": Spec("float", low=0.0, unit="m"),
    "max_rotation_deg": Spec("float", low=0.0, high=180.0, unit="deg"),
    "min_rotation_deg": Spec("float", low=0.0, high=180.0, unit="deg"),
}
#: The options of ``vs-lines sweep`` that set them, which their messages name.
SWEEP_OPTIONS = {"runs": "--runs", "max_translation_m": "--max-translation",
                 "max_rotation_deg": "--max-rotation-deg", "min_rotation_deg": "--min-rotation-deg"}


@dataclass(frozen=True)
class SweepSpec:
    """What to sweep: the scenario, the laws, the number of runs, the seed and the bounds of the start poses."""

    scenario: Scenario
    controllers: tuple[str, ...] = ("plucker",)
    runs: int = 100
    seed: int = 0
    max_translation_m: float = 0.3
    max_rotation_deg: float = 60.0
    unbounded: bool = False  #: an infinite image plane (for starts from which the part cannot be seen)
    #: runs simulated together in one batch (a batched plant: its ``sweep_batch``) or by one worker in turn
    chunk: int = 50
    sim: str = KINEMATIC  #: a plant of :mod:`vs_lines.plants` that serves ``sweep`` (the cell: rendered images)
    condition: str = "nominal"  #: a robustness condition of :data:`vs_lines.studies.conditions.CONDITIONS`
    imaging: str | None = None  #: in the cell: the camera preset replacing the scenario's [imaging] preset
    min_rotation_deg: float = 0.0  #: the start's rotation angle is uniform in [min, max] (hard sets: 60–170°)
    #: in the cell: the part stands up to (m, deg) away from where the cell and the taught image put it, a
    #: placement error the robot is not told about (the paper's use case: parts not placed accurately)
    part_placement_error: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        unknown = [c for c in self.controllers if c not in LAWS]
        if unknown or not self.controllers:
            raise ScenarioError(f"--controller {unknown or self.controllers}: choose among {', '.join(LAWS)}")
        check_fields(self, SWEEP_FIELDS, ScenarioError, SWEEP_OPTIONS)
        metres, degrees = self.part_placement_error
        if not (math.isfinite(metres) and math.isfinite(degrees) and metres >= 0 and 0 <= degrees <= 180):
            raise ScenarioError(f"--placement-error {metres},{degrees}: needs M ≥ 0 [m] and DEG in [0, 180]")
        entry = check_serves(self.sim, "sweep")
        if (metres or degrees) and not entry.renders:
            raise ScenarioError(f"--placement-error moves the part in the cell: add --sim {_with(renders=True)}")
        if self.min_rotation_deg > self.max_rotation_deg:
            raise ScenarioError(f"--min-rotation-deg {self.min_rotation_deg}: must be in [0, --max-rotation-deg "
                                f"{self.max_rotation_deg}] [deg]")
        self.scenario.check_plant(self.sim)
        if self.condition not in CONDITIONS:
            raise ScenarioError(f"--condition {self.condition!r}: choose one of {', '.join(CONDITIONS)}")
        if self.imaging is not None and not entry.renders:
            raise ScenarioError(f"--imaging {self.imaging}: camera presets form the rendered images of --sim "
                                f"{_with(renders=True)}; the {self.sim} plant's conditions are --condition")
        if not entry.feature_conditions and (self.unbounded or self.condition != "nominal"):
            raise ScenarioError(f"--sim {self.sim} sweeps run with the camera's image borders and its own imaging "
                                "([imaging] in the scenario): --unbounded and --condition are for --sim "
                                f"{_with(feature_conditions=True)}")

    @property
    def plant(self) -> PlantEntry:
        """The registry's entry of the plant swept (:mod:`vs_lines.plants`)."""
        return plant(self.sim)

    def cell_scenario(self) -> Scenario:
        """The scenario the cell runs: with the ``imaging`` preset where one is given."""
        return self.scenario.with_imaging(self.imaging) if self.imaging is not None else self.scenario

    def setup(self, controller: str) -> KinematicSetup:
        """The kinematic setup of ``controller`` (with the image borders removed if ``unbounded``)."""
        setup = apply_condition(kinematic_setup(self.scenario, controller=controller), self.condition, self.seed)
        if self.unbounded:
            setup = dataclasses.replace(setup, camera=dataclasses.replace(setup.camera, unbounded=True))
        return setup


def _with(**properties: bool) -> str:
    """The plants ``sweep`` takes that have ``properties``, for a message's fix (``mujoco``)."""
    return " or ".join(choices("sweep", **properties))


def initial_offset(spec: SweepSpec, setup: KinematicSetup, T_part_desired: Array, run: int,
                   accept: Callable[[Array], bool] | None = None) -> tuple[Array, float, float]:
    """T_desired_initial (4, 4) of run ``run``, with its translation [m] and rotation angle [deg]; ``accept``
    (T_part_camera → bool) can refuse more starts (e.g. those the arm cannot reach)."""
    rng = np.random.default_rng([spec.seed, run])
    laser = setup.laser or LaserPointer()
    for _ in range(MAX_DRAWS):
        direction, axis = rng.normal(size=3), rng.normal(size=3)
        translation = direction / np.linalg.norm(direction) * spec.max_translation_m * rng.uniform() ** (1 / 3)
        angle = math.radians(spec.min_rotation_deg + (spec.max_rotation_deg - spec.min_rotation_deg) * rng.uniform())
        offset = make_pose(so3_exp(axis / np.linalg.norm(axis) * angle), translation)
        T = T_part_desired @ offset
        if np.all(T[:3, 3] > 0) and bool(observe(T, setup.lines, setup.camera, laser, None).in_view) and (
                accept is None or accept(T)):
            return offset, float(np.linalg.norm(translation)), math.degrees(angle)
    raise VsLinesError(f"run {run}: no start with the lines in view after {MAX_DRAWS} draws; lower "
                       "--max-translation / --max-rotation-deg or use --unbounded")


def placement_offset(spec: SweepSpec, run: int, up: Array) -> tuple[Array, float, float]:
    """T_part_actual (4, 4) of run ``run``: where its part really stands in the nominal part frame, as a part put
    down on the table a little off: a shift in the table's plane (⟂ ``up``, the world's vertical in the part
    frame) of length uniform up to ``part_placement_error[0]`` [m] and a turn about the vertical uniform up to
    ``[1]`` [deg] (seeded by the run); with its shift [m] and turn [deg]. (A tilt or a vertical shift would sink
    the part into its fixture.)"""
    rng = np.random.default_rng([spec.seed, run, 1])
    up = np.asarray(up, dtype=float) / np.linalg.norm(up)
    direction = rng.normal(size=3)
    direction -= (direction @ up) * up
    metres, degrees = spec.part_placement_error
    translation = direction / np.linalg.norm(direction) * metres * rng.uniform()
    angle = math.radians(degrees) * rng.uniform(-1.0, 1.0)
    return (make_pose(so3_exp(up * angle), translation), float(np.linalg.norm(translation)), abs(math.degrees(angle)))


#: Most runs one worker servoes in the cell in turn, taught once (its records are written when it ends).
CELL_CHUNK = 10


def balanced_chunk(runs: int, workers: int, most: int = CELL_CHUNK) -> int:
    """A chunk size ≤ ``most`` that cuts ``runs`` into a multiple of ``workers`` chunks of nearly one size, so
    that no worker is left with the last chunk alone (50 runs on 2 workers: 6 chunks of ≤ 9, not 5 of 10)."""
    rounds = math.ceil(runs / (max(workers, 1) * most))
    return max(1, math.ceil(runs / (max(workers, 1) * rounds)))


def run_chunk(spec: SweepSpec, controller: str, runs: list[int]) -> list[dict[str, Any]]:
    """Simulate ``runs`` of ``controller`` as one batch; one result record per run."""
    if not spec.plant.batched:
        return run_chunk_in_cell(spec, controller, runs)
    setup = spec.setup(controller)
    desired = spec.scenario.desired_pose()
    drawn = [initial_offset(spec, setup, desired, run) for run in runs]
    result = simulate(setup, desired, desired @ np.stack([d[0] for d in drawn]), keep_history=False)
    return [{
        **_identity(spec, controller, run), "status": str(result.status[i]),
        "converged": bool(result.status[i] == "converged"),
        "steps": int(result.steps[i]), "sim_time_s": round(float(result.steps[i]) * setup.dt, 6),
        "translation_error_m": float(result.translation_error_m[i]),
        "rotation_error_deg": math.degrees(float(result.rotation_error_rad[i])),
        "initial_translation_m": drawn[i][1], "initial_rotation_deg": drawn[i][2],
        "path_length_m": float(result.path_length_m[i]),
        "min_plane_distance_m": float(result.min_plane_distance_m[i]),
        "max_junction_offset_px": float(result.max_junction_offset_px[i]),
        "lines_lost": int(result.lines_lost[i]), "message": str(result.message[i]),
        "accuracy": accuracy_block(result.accuracy, i, str(result.message[i])),
    } for i, run in enumerate(runs)]


def run_chunk_in_cell(spec: SweepSpec, controller: str, runs: list[int]) -> list[dict[str, Any]]:
    """Servo ``runs`` of ``controller`` one after the other in one MuJoCo cell, taught once, from rendered
    images."""
    from vs_lines import cell as vc
    from vs_lines import robot as vr
    from vs_lines.plants import cell_run
    from vs_lines.plants.cell_starts import StartCheck

    scenario = spec.cell_scenario()
    config, loop = cell_config(scenario), cell_loop(scenario, controller=controller, seed=spec.seed)
    session = cell_run.open_session(config, loop.profile, loop.imaging, loop.calibration, loop.render_ahead)
    records: list[dict[str, Any]] = []
    try:
        T_world_part = config.part.T_world_part
        desired = spec.scenario.desired_pose()
        teaching = cell_run.teach(session, T_world_part @ desired)
        check = StartCheck(session.cell, session.robot, T_world_part, teaching.q)
        setup = spec.setup(controller)
        for run in runs:
            placed, placed_m, placed_deg = placement_offset(spec, run, T_world_part[2, :3])
            vc.move_part(session.cell, T_world_part @ placed)  # the part is not where the cell says ...
            offset, translation, rotation = initial_offset(spec, setup, desired, run, accept=check)
            drawn = {"initial_translation_m": translation, "initial_rotation_deg": rotation,
                     "rejected_starts": check.take_counts()}
            if spec.part_placement_error != (0.0, 0.0):
                drawn |= {"placement_translation_m": placed_m, "placement_rotation_deg": placed_deg}
            # ... so the goal, for the errors reported, is the taught view of where it really stands
            goal = teaching._replace(T_world_camera=T_world_part @ placed @ desired)
            try:
                result = cell_run.servo(session, loop, goal, T_world_part @ desired @ offset, T_part_desired=desired)
            except vr.UnreachableError as error:  # one bad run must not cost the sweep the others
                records.append({**_identity(spec, controller, run), "status": "unreachable", "converged": False,
                                "steps": 0, **drawn, "message": str(error),
                                "accuracy": accuracy_block(None, 0, str(error), tcp=True)})
                continue
            if result.status == "interrupted":  # Ctrl-C: the runs finished so far are the chunk's
                break
            records.append({**_identity(spec, controller, run), "status": result.status,
                            "converged": result.status == "converged", "steps": result.steps,
                            "sim_time_s": round(result.steps * loop.dt, 6),
                            "translation_error_m": result.translation_error_m,
                            "rotation_error_deg": math.degrees(result.rotation_error_rad),
                            "tcp_translation_error_m": result.tcp_translation_error_m, **drawn,
                            "lines_lost": result.lines_lost, "message": result.message,
                            "self_occlusion": result.self_occlusion, "cycle_ms": result.timing_ms["cycle"],
                            "accuracy": accuracy_block(result.accuracy, 0, result.message, tcp=True)})
    except KeyboardInterrupt:  # while teaching or drawing a start: keep the runs finished
        pass
    finally:
        session.renderer.close()
    return records


def _identity(spec: SweepSpec, controller: str, run: int) -> dict[str, Any]:
    """The keys that tie a record to its sweep (for resuming); in the cell also where the part stands and, when
    it is not the ideal render, the camera's imaging, so that a results file written with another cell layout
    or camera is not resumed."""
    identity = {"run": run, "controller": controller, "scenario": spec.scenario.name, "sim": spec.sim,
                "seed": spec.seed, "max_translation_m": spec.max_translation_m,
                "max_rotation_deg": spec.max_rotation_deg, "unbounded": spec.unbounded, "condition": spec.condition}
    if spec.min_rotation_deg:  # only when set, so that results files from before the option still resume
        identity["min_rotation_deg"] = spec.min_rotation_deg
    if spec.part_placement_error != (0.0, 0.0):
        identity["part_placement_error"] = list(spec.part_placement_error)
    required = requirement(spec.scenario)
    if required.given:  # only when set, so that results files from before the option still resume
        identity["required_accuracy"] = [required.translation_m, required.rotation_deg]
    if spec.plant.renders:
        part = cell_config(spec.scenario).part
        identity |= {"part_position": part.position.tolist(), "part_rotation_vector": part.rotation_vector.tolist(),
                     "scene": spec.scenario.values["scene"]["preset"]}
        imaging = spec.cell_scenario().imaging()
        if imaging != Imaging():
            identity["imaging"] = imaging.as_dict()
    return identity


def read_results(path: Path) -> list[dict[str, Any]]:
    """The complete records of a results file; a line cut short by a kill is dropped (and rewritten later)."""
    if not path.is_file():
        return []
    records = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return records


BACKENDS = ("local", "ray")


def sweep(spec: SweepSpec, results_path: Path, workers: int | None = None,
          progress: Callable[[int, int], None] | None = None, backend: str = "local") -> dict[str, Any]:
    """Run every (controller, run) not yet in ``results_path``, appending one JSON line each; return the
    summary of all the records of this sweep.

    ``backend`` ``local`` runs chunks in worker processes on this machine; ``ray`` submits them as Ray tasks,
    to the cluster at ``RAY_ADDRESS`` or to a local Ray instance (``pip install "vs-lines[ray]"``)."""
    if backend not in BACKENDS:
        raise ScenarioError(f"--backend {backend!r}: choose one of {', '.join(BACKENDS)}")
    with ResultsFile(results_path) as results:  # locked: a second sweep on it stops at once
        # one record per case, should an older file hold one twice (written before sweeps were locked)
        existing = list({(r["controller"], r["run"]): r for r in results.records() if _belongs(r, spec)}.values())
        done = {(r["controller"], r["run"]) for r in existing}
        todo = [(c, [r for r in chunk if (c, r) not in done]) for c in spec.controllers
                for chunk in _chunks(range(spec.runs), spec.chunk)]
        todo = [(c, runs) for c, runs in todo if runs]
        start, finished, total = time.perf_counter(), 0, sum(len(runs) for _, runs in todo)
        records = list(existing)
        for chunk_records in _completed_chunks(backend, workers, spec, todo):
            results.append(chunk_records)
            records += chunk_records
            finished = len(records) - len(existing)
            if progress is not None:
                progress(finished, total)
    elapsed = time.perf_counter() - start
    return summarise(records, spec, finished / elapsed if finished and elapsed > 0 else 0.0, results_path)


def _completed_chunks(backend: str, workers: int | None, spec: SweepSpec,
                      todo: list[tuple[str, list[int]]]) -> Iterator[list[dict[str, Any]]]:
    """The records of each chunk, as the chunks finish, from local processes or Ray tasks."""
    if backend == "local":
        yield from pool.completed(run_chunk, [(spec, c, runs) for c, runs in todo], workers)
        return
    try:
        import ray
    except ImportError:
        raise ScenarioError('--backend ray needs Ray: pip install "vs-lines[ray]"') from None
    if not ray.is_initialized():
        ray.init(address=os.environ.get("RAY_ADDRESS"), num_cpus=None if os.environ.get("RAY_ADDRESS") else workers,
                 include_dashboard=False, log_to_driver=False)
    task = ray.remote(run_chunk)
    pending = [task.remote(spec, c, runs) for c, runs in todo]
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        yield ray.get(ready[0])


def summarise(records: list[dict[str, Any]], spec: SweepSpec, runs_per_s: float, path: Path) -> dict[str, Any]:
    """The final JSON summary: counts, converged fractions overall and per controller, the failures by status,
    throughput; in the cell also the failures in which the arm hid the trihedron and the starts redrawn."""
    by_controller = {}
    for controller in spec.controllers:
        mine = [r for r in records if r["controller"] == controller]
        converged = [r for r in mine if r["converged"]]
        by_controller[controller] = {
            "runs": len(mine),
            "converged_fraction": len(converged) / len(mine) if mine else 0.0,
            "median_steps": float(np.median([r["steps"] for r in converged])) if converged else None,
        }
    failed = [r for r in records if not r["converged"]]
    summary = {
        "scenario": spec.scenario.name, "sim": spec.sim, "condition": spec.condition, "seed": spec.seed,
        "runs": len(records),
        "converged_fraction": sum(r["converged"] for r in records) / len(records) if records else 0.0,
        "failures": dict(sorted(Counter(r["status"] for r in failed).items())),
        "runs_per_s": round(runs_per_s, 1), "by_controller": by_controller, "results": str(path),
    }
    if spec.plant.renders:
        summary["imaging"] = spec.cell_scenario().imaging().as_dict()
    if spec.plant.has_arm:  # starts the arm cannot reach or hides the part from; failures it occluded
        summary["self_occluded_failures"] = sum(1 for r in failed if r.get("self_occlusion"))
        rejected: Counter[str] = Counter()
        for record in records:
            rejected.update(record.get("rejected_starts", {}))
        summary["rejected_starts"] = dict(sorted(rejected.items()))
    if spec.plant.renders:
        summary["scene"] = spec.scenario.values["scene"]["preset"]
    return summary


def _belongs(record: dict[str, Any], spec: SweepSpec) -> bool:
    if not isinstance(record.get("run"), int) or not isinstance(record.get("controller"), str):
        return False
    identity = _identity(spec, record.get("controller", ""), record.get("run", -1))
    return (all(record.get(key) == value for key, value in identity.items() if key not in ("run", "controller"))
            and record.get("controller") in spec.controllers and 0 <= record.get("run", -1) < spec.runs)


def _chunks(items: Iterable[int], size: int) -> list[list[int]]:
    items = list(items)
    return [items[i:i + size] for i in range(0, len(items), size)]

