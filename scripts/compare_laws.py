"""Compare the paper's law with the classical ones on the same seeded cases; write a markdown report.

For each case set (the nominal one: translation ≤ 0.3 m, rotation ≤ 60°; the hard one: rotation ≤ 170°) it
runs ``vs-lines sweep`` for every controller (results kept as JSON lines next to the report, so a rerun
resumes), then tabulates per controller: converged fraction, steps and sim time to converge, final pose error,
image-space excursion of the junction, lost-visibility count, 3D path length and closest approach to a
singular view (a trihedron plane through the optical centre, §3.4). The tables and the plot are
:mod:`vs_lines.studies.report`'s, as ``vs-lines report`` draws them from any results file. Needs matplotlib
(``.[figures]``).
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from vs_lines.config.scenario import Scenario, load_scenario
from vs_lines.control.laws import LAWS
from vs_lines.geometry.se3 import inverse
from vs_lines.io.provenance import between_markers, stamp
from vs_lines.io.write import write_text
from vs_lines.kinematic.sensors import LaserPointer
from vs_lines.kinematic.teach import teach
from vs_lines.loop.run import CONTROLLERS
from vs_lines.loop.setups import kinematic_setup
from vs_lines.plants.kinematic_run import simulate
from vs_lines.studies.conditions import CONDITIONS
from vs_lines.studies.report import conditions_table, controller_table, plot_comparison
from vs_lines.studies.sweep import SweepSpec, initial_offset, read_results, sweep

CASE_SETS = {"nominal": (0.3, 60.0), "hard": (0.3, 170.0)}
README = Path(__file__).resolve().parents[1] / "README.md"
#: The README's copy of the nominal set's table lies between these lines (written here, never by hand).
BEGIN, END = "<!-- comparison: written by scripts/compare_laws.py -->", "<!-- /comparison -->"
CONDITION_RUNS = 50  #: runs per controller and robustness condition
FEATURE_FILTER_S = 0.4  #: the filtered rows' [control] feature_filter [s]
NOISE = ("noise-0.3px", "noise-0.5px", "noise-1px")


def conditions_section(scenario: Scenario, seed: int, out: Path, runs: int) -> list[str]:
    """Converged fraction and median final pose error per controller under each robustness condition, then
    under the noise conditions again with every law's features filtered; every figure in the text is computed
    from those records or from the scenario's teaching."""
    records = _condition_records(scenario, seed, out, runs, CONDITIONS, "")
    control = {**scenario.values["control"], "feature_filter": FEATURE_FILTER_S}
    filtered = dataclasses.replace(scenario, values={**scenario.values, "control": control})
    smoothed = _condition_records(filtered, seed, out, runs, NOISE, "-filtered")
    return [f"## Robustness conditions (nominal set, {runs} runs each; cell: converged fraction, median final "
            "error mm / °)", "", *conditions_table(records, CONTROLLERS), "",
            _noise_text(scenario, seed, runs, records), "",
            f"### Noise with the features filtered (`[control] feature_filter = {FEATURE_FILTER_S:g}` s, every law)",
            "", *conditions_table(smoothed, CONTROLLERS), "",
            "The filter (`vs_lines/loop/smoothing.py`) low-passes every measured feature with a time constant "
            f"of {FEATURE_FILTER_S:g} s and scales the stop rule's floor to its output. "
            + _filtered_text(records, smoothed), ""]


def _median_mm(records: list[dict[str, Any]], controller: str, condition: str) -> float:
    """The median final translation error [mm] of ``controller``'s runs under ``condition``."""
    errors = [r["translation_error_m"] for r in records if r["controller"] == controller
              and r.get("condition") == condition]
    return 1e3 * float(np.median(errors))


#: The laws the comparisons rank against the paper's: the baselines with 6 DoF (line IBVS leaves the depth free).
BASELINES = tuple(c for c in CONTROLLERS if not c.startswith("plucker") and not LAWS[c].free)


def _noise_text(scenario: Scenario, seed: int, runs: int, records: list[dict[str, Any]]) -> str:
    """What limits the paper's law's depth under noise, with k and the baseline from teaching and the errors
    from the runs (the share along u_l from the same runs re-simulated)."""
    setup = kinematic_setup(scenario)
    k = teach(scenario.desired_pose(), setup.lines, setup.camera, setup.laser).k
    baseline = float(np.linalg.norm((setup.laser or LaserPointer()).origin))
    along, total = along_view_line(scenario, seed, runs, records, "plucker", "noise-1px")
    exact = max(_median_mm(records, c, name) for c in ("plucker", *BASELINES) for name in CONDITIONS
                if name != "nominal" and not name.startswith("noise"))
    points = _median_mm(records, "point-ibvs", "noise-1px")
    distance = scenario.values["desired"]["distance"]
    return (f"Noise on the pixels (σ) limits the paper's law's depth most: the laser spot's coordinate moves by "
            f"k = {abs(k):.0f} px per metre of depth here (b = {baseline:g} m at {distance:g} m), "
            f"so one frame gives the depth to σ/k ({1e3 / abs(k):.0f} mm at σ = 1 px), and a run stops when its "
            "errors have settled within the floor, a few frames' worth: under `noise-1px` "
            f"{1e3 * along:.1f} of its {1e3 * total:.1f} mm median are along the junction's view line (medians over "
            f"its {runs} runs). Point IBVS ({points:.1f} mm) takes its depth from {len(setup.lines.points)} points "
            "with their true depths. "
            "Calibration, hand-eye, laser-line, drop and latency errors leave the taught pose exact, since the "
            "desired features are measured by the same camera: under them the median final errors of the paper's "
            f"law and the 6-DoF baselines are at most {exact:.2g} mm.")


def _filtered_text(records: list[dict[str, Any]], smoothed: list[dict[str, Any]]) -> str:
    """How the laws compare under `noise-1px`, like against like: every law as it stands, then every law with the
    same filter (never one law filtered against the others unfiltered)."""
    def ranking(of: list[dict[str, Any]]) -> tuple[str, dict[str, float]]:
        medians = {c: _median_mm(of, c, "noise-1px") for c in ("plucker", *BASELINES)}
        return min(medians, key=medians.__getitem__), medians

    def sentence(leader: str, medians: dict[str, float]) -> str:
        behind = "" if leader == "plucker" else f", ahead of the paper's law's {medians['plucker']:.1f} mm"
        return f"{leader} ends nearest, at {medians[leader]:.1f} mm{behind}"

    raw, filtered = ranking(records), ranking(smoothed)
    gain = raw[1]["plucker"] / filtered[1]["plucker"]
    return (f"Under `noise-1px`, every law as it stands: {sentence(*raw)}; every law with the same filter: "
            f"{sentence(*filtered)}. The filter takes the paper's law from {raw[1]['plucker']:.1f} to "
            f"{filtered[1]['plucker']:.1f} mm ({gain:.1f}× nearer).")


def along_view_line(scenario: Scenario, seed: int, runs: int, records: list[dict[str, Any]], controller: str,
                    condition: str) -> tuple[float, float]:
    """Medians [m] of the component along the taught junction view line u_l* and of the whole final translation
    error, over ``controller``'s runs under ``condition``, re-simulated from the sweep's own starts and chunks
    (ValueError if the re-run does not end where the records say)."""
    spec = SweepSpec(scenario, (controller,), runs, seed, *CASE_SETS["nominal"], condition=condition)
    setup, desired = spec.setup(controller), scenario.desired_pose()
    errors, junction = [], None
    for start in range(0, runs, spec.chunk):
        offsets = np.stack([initial_offset(spec, setup, desired, run)[0]
                            for run in range(start, min(start + spec.chunk, runs))])
        result = simulate(setup, desired, desired @ offsets)
        assert result.history is not None, "simulate keeps the history by default"
        errors.append((inverse(desired) @ result.history.T_part_camera[-1])[:, :3, 3])  # taught camera frame [m]
        junction = np.reshape(result.teaching.desired.junction, 3)
    error = np.concatenate(errors)
    recorded = sorted(r["translation_error_m"] for r in records
                      if r["controller"] == controller and r.get("condition") == condition)
    if not np.allclose(sorted(np.linalg.norm(error, axis=-1)), recorded, rtol=1e-6, atol=1e-12):
        raise ValueError(f"{controller} under {condition}: the re-run does not end where the records say")
    return float(np.median(np.abs(error @ junction))), float(np.median(np.linalg.norm(error, axis=-1)))


def _condition_records(scenario: Scenario, seed: int, out: Path, runs: int, conditions: Iterable[str],
                       suffix: str) -> list[dict[str, Any]]:
    """The records of every law under each condition (``condition-<name><suffix>.jsonl``, resumed)."""
    records: list[dict[str, Any]] = []
    for name in conditions:
        spec = SweepSpec(scenario, CONTROLLERS, runs, seed, *CASE_SETS["nominal"], condition=name)
        path = out / f"condition-{name}{suffix}.jsonl"
        sweep(spec, path)
        records += [r for r in read_results(path) if r.get("condition") == name]
        print(conditions_table(records, CONTROLLERS)[-1], flush=True)
    return records


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=500, help="runs per controller and case set")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenario", default="complex", help="the taught pose and settings")
    parser.add_argument("--out", type=Path, default=Path("docs/comparison"))
    parser.add_argument("--time-constant", type=float, default=1.0,
                        help="[s] every law's nominal time constant ([control] time_constant); 0: the scenario's "
                             "own gains (default: 1)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    scenario = load_scenario(args.scenario)
    if args.time_constant > 0:
        control = {**scenario.values["control"], "time_constant": args.time_constant}
        scenario = dataclasses.replace(scenario, values={**scenario.values, "control": control})
        gains = (f"every law with the nominal time constant τ = {args.time_constant:g} s at the taught pose "
                 "(`[control] time_constant`: the paper's μ_u, μ_h, μ_l and the baselines' λ derived from it)")
    else:
        gains = "the scenario's own gains (the paper's law and the baselines' λ are not equalised)"
    written = f"Written by `python scripts/compare_laws.py --runs {args.runs} --seed {args.seed}` ({stamp()})."
    lines = [f"# Control laws compared ({args.runs} seeded runs per set, scenario `{scenario.name}`, kinematic)", "",
             written, "",
             f"Gains: {gains}. What each law is given: the paper's law the image lines, the laser spot and the "
             "learned laser line with its k (no calibration); `line-ibvs` the image lines and the true line depths; "
             "`line-ibvs-laser` those and the laser coordinate s with k; `point-ibvs` the junction and edge ends "
             "with their true depths (more than the paper's law gets); `pbvs` the pose estimated from the §4.4 "
             "edges and the **calibrated** laser (more: a calibration the paper's law never needs). In the cell every "
             "baseline's depths and pose are estimated that way.", ""]
    results = {}
    for name, (translation, rotation) in CASE_SETS.items():
        spec = SweepSpec(scenario, CONTROLLERS, args.runs, args.seed, translation, rotation)
        path = args.out / f"{name}.jsonl"
        summary = sweep(spec, path)
        results[name] = [r for r in read_results(path)
                         if r["max_rotation_deg"] == rotation and r.get("condition") == "nominal"]
        speed = f" ({summary['runs_per_s']} runs/s, all laws)" if summary["runs_per_s"] else ""
        lines += [f"## {name}: translation ≤ {translation} m, rotation ≤ {rotation}°{speed}", ""]
        lines += controller_table(results[name], CONTROLLERS) + [""]
        print("\n".join(lines[-len(CONTROLLERS) - 3:]))
    lines += conditions_section(scenario, args.seed, args.out, min(args.runs, CONDITION_RUNS))
    plot_comparison(results, args.out / "comparison.png", CONTROLLERS)
    lines += ["![comparison](comparison.png)", ""]
    write_text(args.out / "report.md", "\n".join(lines))
    if args.out.resolve() == (README.parent / "docs" / "comparison").resolve():
        write_text(README, readme_with(README.read_text(encoding="utf-8"), results["nominal"], written))


def readme_with(readme: str, nominal: list[dict[str, Any]], written: str) -> str:
    """The README with the nominal set's table (and the line saying what wrote it) between its markers."""
    block = "\n".join([*controller_table(nominal, CONTROLLERS), "", written]) + "\n"
    return between_markers(readme, BEGIN, END, block, str(README))


if __name__ == "__main__":
    main()
