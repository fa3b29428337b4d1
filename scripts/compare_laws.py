"""Compare the paper's law with the classical ones on the same seeded cases; write a markdown report.

For each case set (the nominal one: translation ≤ 0.3 m, rotation ≤ 60°; the hard one: rotation ≤ 170°) it
runs ``vs-lines sweep`` for every controller (results kept as JSON lines next to the report, so a rerun
resumes), then tabulates per controller: converged fraction, steps and sim time to converge, final pose error,
image-space excursion of the junction, lost-visibility count, 3D path length and closest approach to a
singular view (a trihedron plane through the optical centre, §3.4). Needs matplotlib (``.[figures]``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vs_lines.servo.conditions import CONDITIONS  # noqa: E402
from vs_lines.servo.run import CONTROLLERS  # noqa: E402
from vs_lines.servo.scenario import load_scenario  # noqa: E402
from vs_lines.servo.sweep import SweepSpec, read_results, sweep  # noqa: E402

CASE_SETS = {"nominal": (0.3, 60.0), "hard": (0.3, 170.0)}
CONDITION_RUNS = 50  #: runs per controller and robustness condition
HEADER = ("| controller | converged | median steps | median sim time [s] | median final error [m] | "
          "median junction excursion [px] | lost view | median path [m] | median closest plane [m] |")


def table(records: list[dict], controllers: tuple[str, ...], dt: float) -> list[str]:
    """Markdown rows, one per controller."""
    rows = [HEADER, "|" + "---|" * 9]
    for controller in controllers:
        mine = [r for r in records if r["controller"] == controller]
        done = [r for r in mine if r["converged"]]
        def median(key: str, source: list[dict]) -> str:
            return f"{np.median([r[key] for r in source]):.3g}" if source else "–"
        lost = sum(r["status"] == "lost_features" for r in mine)
        rows.append(f"| {controller} | {len(done)}/{len(mine)} ({100 * len(done) / max(len(mine), 1):.1f} %) | "
                    f"{median('steps', done)} | {median('sim_time_s', done)} | "
                    f"{median('translation_error_m', mine)} | {median('max_junction_offset_px', mine)} | {lost} | "
                    f"{median('path_length_m', mine)} | {median('min_plane_distance_m', mine)} |")
    return rows


def plot(results: dict[str, list[dict]], controllers: tuple[str, ...], path: Path) -> None:
    """Converged fraction per controller and case set, and the distribution of 3D path lengths."""
    fig, (bars, paths) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    width = 0.8 / len(results)
    for k, (name, records) in enumerate(results.items()):
        fractions = [np.mean([r["converged"] for r in records if r["controller"] == c]) for c in controllers]
        bars.bar(np.arange(len(controllers)) + k * width, fractions, width, label=name)
    bars.set(xticks=np.arange(len(controllers)) + width / 2, xticklabels=controllers, ylim=(0, 1.05),
             title="converged in the full pose")
    bars.legend()
    nominal = results["nominal"]
    paths.boxplot([[r["path_length_m"] for r in nominal if r["controller"] == c and r["converged"]] or [np.nan]
                   for c in controllers], tick_labels=controllers)
    paths.set(title="camera path length, nominal set [m]")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def conditions_section(scenario, seed: int, out: Path, runs: int) -> list[str]:
    """Converged fraction and median final pose error per controller under each robustness condition."""
    header = "| condition | " + " | ".join(CONTROLLERS) + " |"
    rows = ["## Robustness conditions (nominal set, "
            f"{runs} runs each; cell: converged fraction, median final error mm / °)", "", header,
            "|---|" + "---|" * len(CONTROLLERS)]
    for name in CONDITIONS:
        spec = SweepSpec(scenario, CONTROLLERS, runs, seed, *CASE_SETS["nominal"], condition=name)
        path = out / f"condition-{name}.jsonl"
        sweep(spec, path)
        records = [r for r in read_results(path) if r.get("condition") == name]
        cells = []
        for controller in CONTROLLERS:
            mine = [r for r in records if r["controller"] == controller]
            done = np.mean([r["converged"] for r in mine])
            mm = 1e3 * np.median([r["translation_error_m"] for r in mine])
            deg = np.median([r["rotation_error_deg"] for r in mine])
            cells.append(f"{100 * done:.0f} %, {mm:.2g} / {deg:.2g}")
        rows.append(f"| {name} | " + " | ".join(cells) + " |")
        print(rows[-1], flush=True)
    return rows + ["", "Noise on the pixels (σ) limits the depth most: the laser spot's coordinate moves by "
                   "k ≈ 85 px per metre of depth here, so the depth error is about σ/k. Calibration, hand-eye, "
                   "laser-line, drop and latency errors leave the taught pose exact: the desired features are "
                   "measured by the same camera.", ""]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=500, help="runs per controller and case set")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenario", default="complex", help="the taught pose and settings")
    parser.add_argument("--out", type=Path, default=Path("docs/comparison"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    scenario = load_scenario(args.scenario)
    dt = scenario.values["run"]["dt"]
    lines = [f"# Control laws compared ({args.runs} seeded runs per set, scenario `{scenario.name}`, kinematic)", ""]
    results = {}
    for name, (translation, rotation) in CASE_SETS.items():
        spec = SweepSpec(scenario, CONTROLLERS, args.runs, args.seed, translation, rotation)
        path = args.out / f"{name}.jsonl"
        summary = sweep(spec, path)
        results[name] = [r for r in read_results(path)
                         if r["max_rotation_deg"] == rotation and r.get("condition") == "nominal"]
        speed = f" ({summary['runs_per_s']} runs/s, all laws)" if summary["runs_per_s"] else ""
        lines += [f"## {name}: translation ≤ {translation} m, rotation ≤ {rotation}°{speed}", ""]
        lines += table(results[name], CONTROLLERS, dt) + [""]
        print("\n".join(lines[-len(CONTROLLERS) - 3:]))
    lines += conditions_section(scenario, args.seed, args.out, min(args.runs, CONDITION_RUNS))
    plot(results, CONTROLLERS, args.out / "comparison.png")
    lines += ["![comparison](comparison.png)", ""]
    (args.out / "report.md").write_text("\n".join(lines), encoding="utf-8")


if __name__ == "__main__":
    main()
