"""Benchmark the welding cell: rendering, physics, laser ray, Jacobian + damped least squares, the
agreement of MuJoCo's and Pinocchio's camera poses, and the stages of real closed-loop cycles. ``--json``
prints the figures as one JSON object on the last line.

All timings are medians over repeated calls [ms], on whatever CPU/GPU runs this (``MUJOCO_GL``, default egl).
The servo figures come from one run of the built-in ``translation`` scenario per render profile, without a
recording: ``servo_<profile>_nonrender_share`` is (cycle − render) / render of that run, the part of a cycle
that is not the render (imaging, vision, the law, the loop, damped least squares, physics).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections.abc import Callable

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported: it picks its GL backend then

import mujoco
import numpy as np

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines import settings
from vs_lines.geometry import so3_log
from vs_lines.loop.setups import cell_config, cell_loop
from vs_lines.model.arm import READY_Q as READY

XI = np.array([0.03, -0.02, 0.04, 0.10, -0.08, 0.15])  # [m/s, rad/s]


def median_ms(function: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``function()`` [ms] after one warm-up call."""
    function()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter_ns()
        function()
        samples.append(time.perf_counter_ns() - start)
    return float(np.median(samples)) * 1e-6


def kinematics_agreement(cell: vc.Cell, robot: vr.RobotModel, count: int, seed: int) -> tuple[float, float]:
    """Largest position [m] and rotation [rad] difference of the two camera poses over random q."""
    rng = np.random.default_rng(seed)
    worst = np.zeros(2)
    for q in rng.uniform(robot.lower, robot.upper, size=(count, 6)):
        vc.set_joint_positions(cell, q)
        T_mj, T_pin = vc.camera_pose(cell), vr.camera_pose(robot, q)
        rotation = so3_log(T_pin[:3, :3].T @ T_mj[:3, :3])
        error = [np.linalg.norm(T_mj[:3, 3] - T_pin[:3, 3]), np.linalg.norm(rotation)]
        worst = np.maximum(worst, error)
    return float(worst[0]), float(worst[1])


def run(repeats: int, render_repeats: int) -> dict[str, float]:
    """All figures of the benchmark."""
    config = vc.CellConfig()
    cell, robot = vc.make_cell(config), vr.load_robot(config.rig)
    max_m, max_rad = kinematics_agreement(cell, robot, 1000, seed=0)
    q = vr.solve_ik(robot, vc.default_desired_pose(config), READY)
    vc.set_joint_positions(cell, q)
    figures = {}
    profiles = (("render_ms", "quality"), ("render_fast_ms", "fast"), ("render_progressive_ms", "progressive"))
    for key, profile in profiles:
        renderer = vc.make_renderer(cell, profile=profile)  # type: ignore[arg-type]
        figures[key] = median_ms(renderer.render, render_repeats)
        renderer.close()
    qdot = vr.screw_to_qdot(robot, q, XI).qdot
    cell.data.ctrl[:] = qdot
    figures["physics_step_ms"] = median_ms(lambda: mujoco.mj_step(cell.model, cell.data), repeats)
    vc.set_joint_positions(cell, q)
    figures["ray_ms"] = median_ms(lambda: vc.cast_laser(cell), repeats)
    figures["robot_ms"] = median_ms(lambda: vr.screw_to_qdot(robot, vc.joint_positions(cell), XI), repeats)

    def cycle() -> None:
        """One control period of one time step: Jacobian, solve, physics step, kinematics, ray, spot."""
        solution = vr.screw_to_qdot(robot, vc.joint_positions(cell), 0.1 * XI)
        vc.apply_joint_velocity(cell, solution.qdot, config.timestep)

    figures["cycle_nonrender_ms"] = median_ms(cycle, repeats)
    figures["kinematics_max_error_m"] = max_m
    figures["kinematics_max_error_rad"] = max_rad
    return figures


def servo_figures(profile: str, max_steps: int) -> dict[str, float]:
    """Median stage times [ms] of ``max_steps`` cycles of the ``translation`` scenario, and the non-render share."""
    from vs_lines.config.scenario import load_scenario
    from vs_lines.plants import cell_run

    scenario = load_scenario("translation")
    loop = cell_loop(scenario, max_steps=max_steps, render=profile)  # type: ignore[arg-type]
    config = cell_config(scenario)
    session = cell_run.open_session(config, loop.profile, loop.imaging, loop.calibration, loop.render_ahead)
    try:
        T_world_part = config.part.T_world_part
        teaching = cell_run.teach(session, T_world_part @ scenario.desired_pose())
        result = cell_run.servo(session, loop, teaching, T_world_part @ scenario.initial_pose())
    finally:
        session.renderer.close()
    timing = result.timing_ms
    figures = {f"servo_{profile}_{stage}_ms": value for stage, value in timing.items()}
    figures[f"servo_{profile}_nonrender_share"] = (timing["cycle"] - timing["render"]) / timing["render"]
    return figures


def main() -> None:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the figures as JSON on the last line")
    parser.add_argument("--repeats", type=int, default=2000, help="calls per non-rendering figure")
    parser.add_argument("--render-repeats", type=int, default=30, help="renders per rendering figure")
    parser.add_argument("--servo-steps", type=int, default=300, help="closed-loop cycles per render profile (0: none)")
    args = parser.parse_args()
    figures = run(args.repeats, args.render_repeats)
    for profile in settings.RENDER.choices if args.servo_steps > 0 else ():
        figures.update(servo_figures(profile, args.servo_steps))
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:26s} {value:.4g}")


if __name__ == "__main__":
    main()
