"""Reproduce the paper's figures and a results table from the built-in scenarios.

Simulation (§4.5, Figures 8-13): the `simulation` scenario with sequential and with simultaneous activation.
Experiments (§4.6, Figures 15-22): `translation`, `rotation` and `complex`. Each run gives three PNG figures:
the controls (Ω and V), the errors (orientation, image lines, laser) and the trajectories (the trihedron in the
image, the camera in 3D), plus a row of ``results.md``. Needs matplotlib (``pip install ".[figures]"``).

Runs in the ideal-camera simulator (``--sim kinematic``), as the paper's own simulation did.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vs_lines.kinematic import KinematicSetup, SimulationResult, simulate  # noqa: E402
from vs_lines.kinematic.observe import image_segments, junction_pixels  # noqa: E402
from vs_lines.servo.scenario import load_scenario  # noqa: E402

#: (scenario, activation, the paper's figures for controls, errors, trajectories)
RUNS = [
    ("simulation", "sequential", "Figures 8, 9, 10"),
    ("simulation", "simultaneous", "Figures 11, 12, 13"),
    ("translation", None, "Figures 16, 17"),
    ("rotation", None, "Figures 18, 19"),
    ("complex", None, "Figures 21, 22"),
]
AXES = ("x", "y", "z")


def plot_controls(result: SimulationResult, title: str, path: Path) -> None:
    """Ω (eq 43) and V = V_h + V_l (eqs 49, 53) over time, as Figures 8, 11, 16, 18, 21."""
    history = result.history
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    for i, axis in enumerate(AXES):
        left.plot(history.time, history.Omega[:, 0, i], label=f"Ω_{axis}")
        right.plot(history.time, history.V_h[:, 0, i] + history.V_l[:, 0, i], label=f"V_{axis}")
    left.set(title="rotation control Ω [rad/s]", xlabel="t [s]")
    right.set(title="translation control V [m/s]", xlabel="t [s]")
    for ax in (left, right):
        ax.legend(), ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_errors(result: SimulationResult, title: str, path: Path) -> None:
    """Σ‖u−u*‖ (solid), Σ‖h−h*‖ (dotted) and |s−s*| (dashed, px), as Figures 9, 12, 17, 19, 22."""
    history, errors = result.history, result.history.errors
    fig, ax = plt.subplots(figsize=(6.5, 3.6), constrained_layout=True)
    ax.semilogy(history.time, errors.orientation[:, 0], "-", label="orientation Σ‖u−u*‖")
    ax.semilogy(history.time, errors.image[:, 0], ":", label="image Σ‖h−h*‖")
    ax.semilogy(history.time, errors.laser_px[:, 0], "--", label="laser |s−s*| [px]")
    ax.set(xlabel="t [s]", ylim=(1e-10, None))
    fig.suptitle(title, fontsize=9)
    ax.legend(), ax.grid(alpha=0.3, which="both")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_trajectories(setup: KinematicSetup, result: SimulationResult, T_desired: np.ndarray, title: str,
                      path: Path) -> None:
    """The trihedron in the image (start, taught, junction path) and the camera in 3D, as Figures 10, 13, 17,
    19, 22."""
    T = result.history.T_part_camera[:, 0]
    fig = plt.figure(figsize=(10, 4.2), constrained_layout=True)
    image = fig.add_subplot(1, 2, 1)
    for segments, style, label in ((image_segments(T[0], setup.lines, setup.camera), ":", "start"),
                                   (image_segments(T_desired, setup.lines, setup.camera), "-", "taught")):
        for i, segment in enumerate(segments):
            image.plot(segment[:, 0], segment[:, 1], style, color=f"C{i}", label=label if i == 0 else None)
    junction = junction_pixels(T, setup.lines, setup.camera)
    image.plot(junction[:, 0], junction[:, 1], "k-", lw=1, label="junction path")
    image.set(xlim=(0, setup.camera.width), ylim=(setup.camera.height, 0), aspect="equal", title="image [px]")
    image.legend(loc="lower right", fontsize=8)
    space = fig.add_subplot(1, 2, 2, projection="3d")
    for i, (start, end) in enumerate(zip(setup.lines.starts, setup.lines.ends, strict=True)):
        space.plot(*np.stack([start, end]).T, color=f"C{i}", lw=3)
    space.plot(*T[:, :3, 3].T, "k-", lw=1)
    space.scatter(*T[0, :3, 3], color="k", marker="o", label="start")
    space.scatter(*T_desired[:3, 3], color="r", marker="*", s=80, label="taught")
    space.set(title="camera path, part frame [m]", xlabel="x", ylabel="y", zlabel="z")
    space.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/figures"), help="output folder")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rows = ["| scenario | activation | paper | status | steps | sim time [s] | translation error [m] | "
            "rotation error [°] | laser error [px] | max ‖ω‖ [rad/s] |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, activation, figures in RUNS:
        scenario = load_scenario(name)
        setup = scenario.kinematic_setup(activation=activation)
        desired = scenario.desired_pose()
        result = simulate(setup, desired, scenario.initial_pose())
        label = f"{name}-{setup.schedule.mode.value}"
        title = f"{name}, {setup.schedule.mode.value} activation (kinematic) — cf. the paper's {figures}"
        plot_controls(result, title, args.out / f"{label}-controls.png")
        plot_errors(result, title, args.out / f"{label}-errors.png")
        plot_trajectories(setup, result, desired, title, args.out / f"{label}-trajectories.png")
        max_omega = float(np.linalg.norm(result.history.screw[:, 0, 3:], axis=-1).max())
        rows.append(f"| {name} | {setup.schedule.mode.value} | {figures} | {result.status[0]} | {result.steps[0]} | "
                    f"{result.steps[0] * setup.dt:.2f} | {result.translation_error_m[0]:.1e} | "
                    f"{np.degrees(result.rotation_error_rad[0]):.1e} | {result.errors.laser_px[0]:.1e} | "
                    f"{max_omega:.3g} |")
        print(rows[-1])
    (args.out / "results.md").write_text("\n".join(rows) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
