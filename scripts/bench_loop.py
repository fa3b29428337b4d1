"""Benchmark the closed loop in the cell per render profile and per camera and scene (``--imaging``,
``--scene``: every pair of the presets given), side by side: for every built-in scenario, the servo's cycles
per second of wall time, the time of each stage of a cycle, and the final pose errors. ``--json`` prints the
figures as one JSON object on the last line.

Each scenario is taught and servoed once per variant (a render profile, rendering ahead or not), the variants
alternating their order from one scenario to the next (A/B, B/A, ...) so that a machine whose speed drifts
favours none. No recording. Per run:

- ``cycles_per_s``: servo cycles over the servo's wall time (teaching left out);
- ``render_ms``: median duration of a draw in the renderer's GL thread; ``cycle_ms``: median wall time of a
  cycle; ``rest_ms`` = cycle − render, the part of a cycle the render does not cover (rendering ahead, the
  vision, the law, damped least squares and physics run while the next frame is drawn, so only what exceeds
  the draw counts); ``nonrender_share`` = rest / render;
- ``cpu_ms_per_cycle``: the process's CPU time (all its threads) over the servo, per cycle: what a cycle costs
  whatever else loads the machine (on idle cores the serial loop's wall time per cycle, at most);
- ``stages_ms``: the median time of each stage of a cycle [ms]: the draw (``render``, in the GL thread), each
  image formation step (``formation_lens``, ``_blur``, ``_exposure``, ``_noise``, ``_quantise``, ``_jpeg``),
  the ``vision``, the law (``control``), damped least squares (``robot``), ``physics``, and the ``cycle``;
- ``translation_error_mm``, ``rotation_error_deg``: the final camera pose against the taught one (ground truth).

Per variant: the median cycles per second and non-render share, the worst final errors, how many converged;
and ``cycles_per_s_ratio``: the first variant's median cycles per second over each other's.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported: it picks its GL backend then

import numpy as np

from vs_lines.config.scenario import builtin_scenarios, load_scenario
from vs_lines.io import write_text
from vs_lines.io.progress import SERVOING, Phase
from vs_lines.io.provenance import stamp
from vs_lines.loop.run_cell import teach_and_servo
from vs_lines.loop.setups import cell_loop
from vs_lines.model.imaging import PRESET
from vs_lines.model.scenery import PRESET as SCENE_PRESET

#: name: (render profile, render ahead)
VARIANTS = {"progressive": ("progressive", True), "quality": ("quality", True), "fast": ("fast", True),
            "progressive-serial": ("progressive", False), "quality-serial": ("quality", False),
            "fast-serial": ("fast", False)}


def run_once(name: str, variant: str, max_steps: int | None, imaging: str | None = None,
             scene: str | None = None) -> dict[str, Any]:
    """Teach and servo the built-in scenario ``name`` with ``variant`` (and the ``imaging`` and ``scene``
    presets, else the scenario's); its figures."""
    profile, ahead = VARIANTS[variant]
    scenario = load_scenario(name).with_scene(scene)
    if imaging is not None:
        scenario = scenario.with_imaging(imaging)
    loop = cell_loop(scenario, max_steps=max_steps, render=profile, render_ahead=ahead)  # type: ignore[arg-type]
    started: list[float] = []

    def phase(current: Phase) -> None:
        if current == SERVOING:
            started.extend((time.perf_counter(), time.process_time()))

    result = teach_and_servo(scenario, loop, on_phase=phase).result
    wall, cpu = time.perf_counter() - started[0], time.process_time() - started[1]
    timing = result.timing_ms
    rest = timing["cycle"] - timing["render"]
    return {"status": result.status, "steps": result.steps, "cycles_per_s": result.steps / wall,
            "cpu_ms_per_cycle": cpu / result.steps * 1e3,
            "render_ms": timing["render"], "cycle_ms": timing["cycle"], "rest_ms": rest,
            "nonrender_share": rest / timing["render"], "vision_ms": timing["vision"],
            "stages_ms": {key: round(value, 3) for key, value in timing.items() if key != "frame"},
            "translation_error_mm": result.translation_error_m * 1e3,
            "rotation_error_deg": math.degrees(result.rotation_error_rad)}


def summarise(runs: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """A case's figures over its scenarios: medians of the rates and of each stage, the worst final errors."""
    values = list(runs.values())
    stages = sorted({stage for r in values for stage in r["stages_ms"]})
    return {"cycles_per_s_median": float(np.median([r["cycles_per_s"] for r in values])),
            "render_ms_median": float(np.median([r["render_ms"] for r in values])),
            "rest_ms_median": float(np.median([r["rest_ms"] for r in values])),
            "cpu_ms_per_cycle_median": float(np.median([r["cpu_ms_per_cycle"] for r in values])),
            "nonrender_share_median": float(np.median([r["nonrender_share"] for r in values])),
            "stages_ms_median": {stage: float(np.median([r["stages_ms"].get(stage, 0.0) for r in values]))
                                 for stage in stages},
            "max_translation_error_mm": max(r["translation_error_mm"] for r in values),
            "max_rotation_error_deg": max(r["rotation_error_deg"] for r in values),
            "converged": sum(r["status"] == "converged" for r in values), "runs": len(values),
            "scenarios": runs}


def main() -> None:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variant", action="append", choices=VARIANTS,
                        help="a render profile (and whether it renders ahead); repeat (default: progressive, quality)")
    parser.add_argument("--imaging", action="append", choices=PRESET.choices,
                        help="an [imaging] preset; repeat (default: the scenario's)")
    parser.add_argument("--scene", action="append", choices=SCENE_PRESET.choices,
                        help="a [scene] preset; repeat (default: the scenario's)")
    parser.add_argument("--scenario", action="append", help="a built-in scenario; repeat (default: all)")
    parser.add_argument("--max-steps", type=int, help="override each scenario's step budget in the cell")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON on the last line")
    parser.add_argument("--write", type=Path, metavar="PAGE.md",
                        help="also write the per-stage table, stamped with the commit and date, to this page")
    args = parser.parse_args()
    cases = {_label(v, i, c): (v, i, c) for v, i, c in itertools.product(args.variant or ["progressive", "quality"],
                                                                        args.imaging or [None], args.scene or [None])}
    names = args.scenario or list(builtin_scenarios())
    runs: dict[str, dict[str, dict[str, Any]]] = {case: {} for case in cases}
    for k, name in enumerate(names):
        for case in list(cases) if k % 2 == 0 else list(cases)[::-1]:  # A/B, then B/A
            runs[case][name] = figures = run_once(name, *cases[case][:1], args.max_steps, *cases[case][1:])
            if not args.json:
                print(f"{name:20s} {case:34s} {figures['status']:10s} {figures['cycles_per_s']:6.1f} cycles/s  "
                      + "  ".join(f"{stage} {ms:.2f}" for stage, ms in figures["stages_ms"].items())
                      + f"  {figures['translation_error_mm']:.3f} mm", flush=True)
    report: dict[str, Any] = {"cases": {case: summarise(runs[case]) for case in cases}}
    first = report["cases"][next(iter(cases))]["cycles_per_s_median"]
    report["cycles_per_s_ratio"] = {c: first / report["cases"][c]["cycles_per_s_median"] for c in list(cases)[1:]}
    if args.write is not None:
        write_text(args.write, stage_table(report, names))
    if args.json:
        print(json.dumps(report))
        return
    for case, figures in report["cases"].items():
        stages = "  ".join(f"{stage} {ms:.2f}" for stage, ms in figures["stages_ms_median"].items())
        print(f"{case}: {figures['cycles_per_s_median']:.1f} cycles/s  {stages} ms; worst "
              f"{figures['max_translation_error_mm']:.3f} mm / {figures['max_rotation_error_deg']:.4f}°, "
              f"{figures['converged']}/{figures['runs']} converged")
    ratios = {case: round(ratio, 2) for case, ratio in report["cycles_per_s_ratio"].items()}
    print("cycles/s ratio (the first case over each):", ratios)


#: The stages of a cycle, in the order of the table's columns (those no case had are left out).
STAGES = ("render", "formation_lens", "formation_blur", "formation_exposure", "formation_noise",
          "formation_quantise", "formation_jpeg", "vision", "control", "robot", "physics", "cycle")


def stage_table(report: dict[str, Any], names: list[str]) -> str:
    """The page of :func:`main`'s ``report``: per case its cycles/s, its ratio to the first case and each
    stage's median [ms] (the render in the GL thread, the rest in the loop's: with rendering ahead a cycle
    takes the longer of the two, not their sum), stamped."""
    cases = report["cases"]
    stages = [s for s in STAGES if any(s in c["stages_ms_median"] for c in cases.values())]
    first = next(iter(cases))
    lines = ["# The closed loop's stages per camera and scene", "",
             f"Written by `scripts/bench_loop.py --write` ({stamp()}); scenarios: {', '.join(names)}; medians "
             "over the scenarios of each run's per-cycle medians; the cases alternated A/B per scenario. The "
             "render runs in its GL thread while the loop measures the last frame, so a cycle takes the "
             "longer of the render and the rest, not their sum.", "",
             "| case | cycles/s | ratio to " + first + " | " + " | ".join(f"{s} [ms]" for s in stages) + " |",
             "|---|---|---|" + "---|" * len(stages)]
    for case, figures in cases.items():
        ratio = figures["cycles_per_s_median"] and cases[first]["cycles_per_s_median"] / figures["cycles_per_s_median"]
        cells = [f"{figures['stages_ms_median'][s]:.2f}" if s in figures["stages_ms_median"] else "–" for s in stages]
        lines.append(f"| {case} | {figures['cycles_per_s_median']:.1f} | {ratio:.2f} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _label(variant: str, imaging: str | None, scene: str | None) -> str:
    """A case's name: ``progressive industrial+shop`` (the scenario's own presets where not given)."""
    return f"{variant} {imaging or 'scenario'}+{scene or 'scenario'}"


if __name__ == "__main__":
    main()
