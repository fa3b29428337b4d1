"""Benchmark the closed loop in the cell per render profile, side by side: for every built-in scenario, the
servo's cycles per second of wall time, the render and the rest of a cycle, and the final pose errors.
``--json`` prints the figures as one JSON object on the last line.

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
- ``translation_error_mm``, ``rotation_error_deg``: the final camera pose against the taught one (ground truth).

Per variant: the median cycles per second and non-render share, the worst final errors, how many converged;
and ``cycles_per_s_ratio``: the first variant's median cycles per second over each other's.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported: it picks its GL backend then

import numpy as np

from vs_lines.config.scenario import builtin_scenarios, load_scenario
from vs_lines.io.progress import SERVOING, Phase
from vs_lines.loop.run_cell import teach_and_servo
from vs_lines.loop.setups import cell_loop

#: name: (render profile, render ahead)
VARIANTS = {"progressive": ("progressive", True), "quality": ("quality", True), "fast": ("fast", True),
            "progressive-serial": ("progressive", False), "quality-serial": ("quality", False),
            "fast-serial": ("fast", False)}


def run_once(name: str, variant: str, max_steps: int | None) -> dict[str, Any]:
    """Teach and servo the built-in scenario ``name`` with ``variant``; its figures."""
    profile, ahead = VARIANTS[variant]
    scenario = load_scenario(name)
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
            "translation_error_mm": result.translation_error_m * 1e3,
            "rotation_error_deg": math.degrees(result.rotation_error_rad)}


def summarise(runs: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """A variant's figures over its scenarios."""
    values = list(runs.values())
    return {"cycles_per_s_median": float(np.median([r["cycles_per_s"] for r in values])),
            "render_ms_median": float(np.median([r["render_ms"] for r in values])),
            "rest_ms_median": float(np.median([r["rest_ms"] for r in values])),
            "cpu_ms_per_cycle_median": float(np.median([r["cpu_ms_per_cycle"] for r in values])),
            "nonrender_share_median": float(np.median([r["nonrender_share"] for r in values])),
            "max_translation_error_mm": max(r["translation_error_mm"] for r in values),
            "max_rotation_error_deg": max(r["rotation_error_deg"] for r in values),
            "converged": sum(r["status"] == "converged" for r in values), "runs": len(values),
            "scenarios": runs}


def main() -> None:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variant", action="append", choices=VARIANTS,
                        help="a render profile (and whether it renders ahead); repeat (default: progressive, quality)")
    parser.add_argument("--scenario", action="append", help="a built-in scenario; repeat (default: all)")
    parser.add_argument("--max-steps", type=int, help="override each scenario's step budget in the cell")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON on the last line")
    args = parser.parse_args()
    variants = args.variant or ["progressive", "quality"]
    names = args.scenario or list(builtin_scenarios())
    runs: dict[str, dict[str, dict[str, Any]]] = {v: {} for v in variants}
    for k, name in enumerate(names):
        for variant in variants if k % 2 == 0 else variants[::-1]:
            runs[variant][name] = figures = run_once(name, variant, args.max_steps)
            if not args.json:
                print(f"{name:20s} {variant:18s} {figures['status']:10s} {figures['cycles_per_s']:6.1f} cycles/s  "
                      f"render {figures['render_ms']:5.2f} ms  rest {figures['rest_ms']:5.2f} ms "
                      f"({100 * figures['nonrender_share']:3.0f} %)  cpu {figures['cpu_ms_per_cycle']:5.2f} ms  "
                      f"{figures['translation_error_mm']:.3f} mm  "
                      f"{figures['rotation_error_deg']:.4f}°", flush=True)
    report: dict[str, Any] = {"variants": {v: summarise(runs[v]) for v in variants}}
    first = report["variants"][variants[0]]["cycles_per_s_median"]
    report["cycles_per_s_ratio"] = {v: first / report["variants"][v]["cycles_per_s_median"] for v in variants[1:]}
    if args.json:
        print(json.dumps(report))
    else:
        for variant, figures in report["variants"].items():
            print(f"{variant}: {figures['cycles_per_s_median']:.1f} cycles/s, rest "
                  f"{100 * figures['nonrender_share_median']:.0f} % of the render, worst "
                  f"{figures['max_translation_error_mm']:.3f} mm / {figures['max_rotation_error_deg']:.4f}°, "
                  f"{figures['converged']}/{figures['runs']} converged")
        print("cycles/s ratio:", {v: round(r, 2) for v, r in report["cycles_per_s_ratio"].items()})


if __name__ == "__main__":
    main()
