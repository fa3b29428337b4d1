"""Benchmark the paper's law and the kinematic simulator.

Reports medians: one evaluation of the complete law (three lines, rotation + translation + depth) [µs], one
kinematic step (observe + law + SE(3) integration, one run) [µs], and the batch throughputs: law evaluations
per second over a batch of independent runs, and simulated run-steps per second of the batched simulator.
``--json`` prints the figures as one JSON object on the last line.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable

import numpy as np

from vs_lines.config.scenario import load_scenario
from vs_lines.control import Gains, plucker_law
from vs_lines.geometry import LineFeatures, make_pose, so3_exp
from vs_lines.kinematic import observe
from vs_lines.loop.setups import kinematic_setup
from vs_lines.plants.kinematic_run import simulate


def median_seconds(function: Callable[[], object], calls: int, rounds: int = 15) -> float:
    """Median over ``rounds`` of the mean time of ``calls`` calls [s], after a warm-up."""
    function()
    samples = []
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(calls):
            function()
        samples.append((time.perf_counter() - start) / calls)
    return float(np.median(samples))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    parser.add_argument("--batch", type=int, default=10_000, help="runs per batched law evaluation")
    parser.add_argument("--sim-batch", type=int, default=500, help="runs in the batched simulation")
    args = parser.parse_args()

    scenario = load_scenario("complex")
    setup = kinematic_setup(scenario)
    desired_pose, initial_pose = scenario.desired_pose(), scenario.initial_pose()
    single = simulate(setup, desired_pose, initial_pose, keep_history=False)
    teaching = single.teaching
    current = observe(initial_pose, setup.lines, setup.camera, setup.laser, teaching.laser_line).features
    gains = Gains()
    law_s = median_seconds(lambda: plucker_law(current, teaching.desired, gains, teaching.k, (1.0, 1.0)), 2000)

    rng = np.random.default_rng(0)
    batch_poses = initial_pose @ np.stack([make_pose(so3_exp(rng.normal(scale=0.1, size=3)),
                                                     rng.normal(scale=0.02, size=3)) for _ in range(args.batch)])
    batch = observe(batch_poses, setup.lines, setup.camera, setup.laser, teaching.laser_line).features
    batch = LineFeatures(batch.h, batch.u, batch.junction, batch.laser)
    ones = np.ones(args.batch)
    batch_s = median_seconds(lambda: plucker_law(batch, teaching.desired, gains, teaching.k, (ones, ones)), 5, 7)

    sim_poses = batch_poses[: args.sim_batch]
    start = time.perf_counter()
    swept = simulate(setup, desired_pose, sim_poses, keep_history=False)
    sim_s = time.perf_counter() - start
    figures = {
        "law_us": round(law_s * 1e6, 2),
        "kinematic_step_us": round(single.timing_ms["cycle"] * 1e3, 1),
        "batch_law_evals_per_s": round(args.batch / batch_s),
        "batch_runs": args.sim_batch,
        "batch_run_steps_per_s": round(int(swept.steps.sum()) / sim_s),
        "batch_runs_per_s": round(args.sim_batch / sim_s, 1),
        "batch_converged_fraction": float(np.mean(swept.status == "converged")),
    }
    for key, value in figures.items():
        print(f"{key:>26}: {value}")
    if args.json:
        print(json.dumps(figures))


if __name__ == "__main__":
    main()
