"""The stated accuracy's coverage study: runs under named conditions, each taught afresh (its own seed, so that
no two runs share the taught reference's error), the stated bound against the true error.

A run is *covered* when its true translation and rotation errors are both within their stated bounds (which
hold together at 95 %, :mod:`vs_lines.loop.accuracy`). The table gives, per condition and pooled: runs,
converged, the covered share of the converged runs (translation, rotation, both) and the median true/bound.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from vs_lines.config.scenario import Scenario, load_scenario
from vs_lines.geometry.se3 import make_pose, so3_exp, so3_log
from vs_lines.geometry.vectors import Array
from vs_lines.loop.accuracy import accuracy_block
from vs_lines.plants import KINEMATIC, plant
from vs_lines.plants.kinematic_run import simulate
from vs_lines.studies.sweep import SweepSpec, initial_offset

#: The start of a cell run of the study: the scenario's initial pose moved by up to this [m], [deg] (seeded).
CELL_JITTER = (0.02, 3.0)


@dataclass(frozen=True)
class Condition:
    """One row of the study: a scenario (by name, or with its taught ``distance_m`` changed), the plant, and
    for the kinematic plant a robustness condition, for the cell an [imaging] and a [scene] preset."""

    name: str
    scenario: str = "complex"
    sim: str = KINEMATIC  #: a plant of :mod:`vs_lines.plants`
    condition: str = "nominal"
    imaging: str | None = None
    scene: str | None = None
    distance_m: float | None = None
    inside: bool = True  #: the bound claims to cover it (False: an error the images cannot see)

    def load(self) -> Scenario:
        """The condition's scenario."""
        scenario = load_scenario(self.scenario)
        if self.imaging is not None:
            scenario = scenario.with_imaging(self.imaging)
        if self.scene is not None:
            scenario = scenario.with_scene(self.scene)
        if self.distance_m is not None:
            desired = {**scenario.values["desired"], "distance": self.distance_m}
            scenario = dataclasses.replace(scenario, values={**scenario.values, "desired": desired})
        return scenario


def run_condition(condition: Condition, runs: int, seed: int = 0, per_teaching: int = 1,
                  progress: Callable[[int, int], None] | None = None) -> list[dict[str, Any]]:
    """``runs`` runs of ``condition``: teaching i (seed ``seed + i``) serves ``per_teaching`` runs in a row (1:
    every run taught afresh; more, for a quicker look at the cost of runs that share the taught reference's
    error, kinematic only); a record each."""
    scenario = condition.load()
    records: list[dict[str, Any]] = []
    for i in range(math.ceil(runs / per_teaching)):
        count = min(per_teaching, runs - i * per_teaching)
        if plant(condition.sim).batched:
            batch = _kinematic_runs(condition, scenario, seed + i, count)
        else:
            batch = [_cell_run(condition, scenario, seed + i) for _ in range(count)]
        records += [{"condition": condition.name, "seed": seed + i, **record} for record in batch]
        if progress is not None:
            progress(len(records), runs)
    return records


def _kinematic_runs(condition: Condition, scenario: Scenario, seed: int, count: int) -> list[dict[str, Any]]:
    """``count`` kinematic runs from a sweep's starts (seeded) under the condition, taught once."""
    spec = SweepSpec(scenario, ("plucker",), count, seed, sim=condition.sim, condition=condition.condition)
    setup = spec.setup("plucker")
    desired = scenario.desired_pose()
    starts = np.stack([desired @ initial_offset(spec, setup, desired, run)[0] for run in range(count)])
    result = simulate(setup, desired, starts, keep_history=False)
    return [{"status": str(result.status[i]), "converged": bool(result.status[i] == "converged"),
             "steps": int(result.steps[i]), "translation_error_m": float(result.translation_error_m[i]),
             "rotation_error_deg": math.degrees(float(result.rotation_error_rad[i])),
             "accuracy": accuracy_block(result.accuracy, i, str(result.message[i]))} for i in range(count)]


def _cell_run(condition: Condition, scenario: Scenario, seed: int) -> dict[str, Any]:
    """One cell run from the scenario's initial pose moved by a seeded :data:`CELL_JITTER`, its camera's noise
    seeded too."""
    from vs_lines.loop.run import run_in_cell  # MuJoCo, Pinocchio and OpenCV: only for the cell

    rng = np.random.default_rng([seed, 7])
    direction, axis = rng.normal(size=3), rng.normal(size=3)
    shift = direction / np.linalg.norm(direction) * CELL_JITTER[0] * rng.uniform()
    turn = axis / np.linalg.norm(axis) * math.radians(CELL_JITTER[1]) * rng.uniform()
    initial = scenario.values["initial"]
    T = make_pose(so3_exp(np.asarray(initial["rotation_vector"])), initial["translation"]) @ make_pose(
        so3_exp(turn), shift)
    moved = {"translation": tuple(T[:3, 3].tolist()), "rotation_vector": tuple(so3_log(T[:3, :3]).tolist())}
    scenario = dataclasses.replace(scenario, values={**scenario.values, "initial": moved})
    summary = run_in_cell(scenario, seed=seed)
    final = summary["final"]
    return {"status": summary["status"], "message": summary["message"], "converged": summary["converged"],
            "steps": summary["steps"],
            "translation_error_m": final["translation_error_m"], "rotation_error_deg": final["rotation_error_deg"],
            "tcp_translation_error_m": final.get("tcp_translation_error_m"), "accuracy": summary["accuracy"]}


def _ratios(records: list[dict[str, Any]], truth: str, bound: str) -> tuple[Array, Array]:
    true = np.array([r.get(truth) if r.get(truth) is not None else np.nan for r in records], dtype=float)
    stated = np.array([(r["accuracy"] or {}).get(bound) or np.nan for r in records], dtype=float)
    return true, stated


def coverage_row(name: str, records: list[dict[str, Any]]) -> dict[str, Any]:
    """The table's row of ``records`` (one condition, or all pooled)."""
    converged = [r for r in records if r["converged"]]
    t, tb = _ratios(converged, "translation_error_m", "translation_m")
    r, rb = _ratios(converged, "rotation_error_deg", "rotation_deg")
    with np.errstate(invalid="ignore", divide="ignore"):
        covered_t, covered_r = t <= tb, r <= rb
        row = {"condition": name, "runs": len(records), "converged": len(converged),
               "translation_covered": _share(covered_t), "rotation_covered": _share(covered_r),
               "covered": _share(covered_t & covered_r),
               "median_true_over_bound_translation": _median(t / tb),
               "median_true_over_bound_rotation": _median(r / rb),
               "median_translation_mm": _median(1e3 * t), "worst_translation_mm": _max(1e3 * t),
               "median_rotation_deg": _median(r), "worst_rotation_deg": _max(r)}
        if any("tcp_translation_error_m" in x for x in converged):
            tcp, tcpb = _ratios(converged, "tcp_translation_error_m", "tcp_translation_m")
            row |= {"tcp_covered": _share(tcp <= tcpb), "median_tcp_mm": _median(1e3 * tcp),
                    "median_tcp_bound_mm": _median(1e3 * tcpb)}
    return row


def _share(mask: Array) -> float | None:
    return float(np.mean(mask)) if mask.size else None


def _median(values: Array) -> float | None:
    finite = values[np.isfinite(values)]
    return float(np.median(finite)) if finite.size else None


def _max(values: Array) -> float | None:
    finite = values[np.isfinite(values)]
    return float(np.max(finite)) if finite.size else None


def coverage_table(records: Iterable[dict[str, Any]], inside: set[str]) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """The rows per condition (in the order first seen) and the pooled row over the conditions ``inside``
    the bound's claim."""
    records = list(records)
    names = list(dict.fromkeys(r["condition"] for r in records))
    rows = [coverage_row(name, [r for r in records if r["condition"] == name]) for name in names]
    return rows, coverage_row("pooled (inside the bound's claim)", [r for r in records if r["condition"] in inside])
