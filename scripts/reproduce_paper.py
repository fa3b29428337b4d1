"""Reproduce the paper's figures and a results table from the built-in scenarios.

Simulation (§4.5, Figures 8-13): the `simulation` scenario with sequential and with simultaneous activation, in
the ideal-camera simulator as the paper's own simulation. Experiments (§4.6, Figures 15-22): `translation`,
`rotation`, `complex` and `complex_equal_gains`, from rendered images in the MuJoCo cell (``--sim mujoco``, the
default; ``--sim kinematic`` runs them ideally). Each run gives three PNG figures — the controls (Ω and V), the
errors (orientation, image lines, laser) and the trajectories (the trihedron in the image, the camera in 3D) —
and a row of the results table. The runs' figures are kept raw in ``results.jsonl`` (with the commit and date
they were measured at); the table in ``results.md`` and in the README's *Reproducing the paper* section is made
from them alone, so that ``--check`` (run by the tests) can tell whether the committed tables are the script's.
Needs matplotlib (``pip install ".[figures]"``) to run; ``--tables`` and ``--check`` do not.

    python scripts/reproduce_paper.py            # run everything: figures, results.jsonl, the tables
    python scripts/reproduce_paper.py --tables   # the tables again from results.jsonl
    python scripts/reproduce_paper.py --check    # exit 1 if a committed table is not what results.jsonl gives
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from vs_lines import plants
from vs_lines.config.scenario import Scenario, load_scenario
from vs_lines.geometry.se3 import inverse
from vs_lines.io.provenance import between_markers, stamp
from vs_lines.io.write import write_text
from vs_lines.kinematic import orthogonal_trihedron
from vs_lines.kinematic.observe import image_segments, junction_pixels
from vs_lines.loop.setups import cell_loop, kinematic_setup
from vs_lines.plants.kinematic_run import simulate

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: The README's table lies between these lines.
BEGIN, END = "<!-- results: written by scripts/reproduce_paper.py -->", "<!-- /results -->"
HEADER = ("| scenario | simulator | activation | paper | status | steps | sim time [s] | translation error [m] "
          "(stated bound) | rotation error [°] (stated bound) | laser error [px] | max ‖ω‖∞ [rad/s] |")

SIMULATION = [("simulation", "sequential", "Figures 8, 9, 10"), ("simulation", "simultaneous", "Figures 11, 12, 13")]
EXPERIMENTS = [("translation", None, "Figures 15, 16, 17"), ("rotation", None, "Figures 18, 19"),
               ("complex", None, "Figures 20, 21, 22"), ("complex_equal_gains", None, "§4.6, equal gains")]
AXES = ("x", "y", "z")


class Trace(NamedTuple):
    """What the figures show of one run, S samples."""

    time: np.ndarray  #: (S,) [s]
    Omega: np.ndarray  #: (S, 3) [rad/s]
    V: np.ndarray  #: (S, 3) [m/s]
    orientation: np.ndarray  #: (S,)
    image: np.ndarray  #: (S,)
    laser_px: np.ndarray  #: (S,)
    junction_px: np.ndarray  #: (S, 2)
    positions: np.ndarray  #: (S, 3) camera centre, part frame [m]
    start_segments: np.ndarray  #: (n, 2, 2) the lines in the first image [px]
    taught_segments: np.ndarray  #: (n, 2, 2) the taught lines [px]
    width: int
    height: int


class Row(NamedTuple):
    status: str
    steps: int
    sim_time_s: float
    translation_error_m: float
    rotation_error_deg: float
    laser_error_px: float
    max_omega: float
    bound_translation_m: float  #: the run's stated 95 % bound on its translation error (NaN: none stated)
    bound_rotation_deg: float  #: ... on its rotation error


def bounds(accuracy: Any) -> tuple[float, float]:
    """The stated bounds (translation [m], rotation [°]) of the first run of ``accuracy`` (NaN: none)."""
    if accuracy is None:
        return float("nan"), float("nan")
    return (float(np.asarray(accuracy.translation_m, dtype=float).ravel()[0]),
            float(np.asarray(accuracy.rotation_deg, dtype=float).ravel()[0]))


def kinematic_trace(scenario: Scenario, activation: str | None) -> tuple[Trace, Row]:
    """Run in the ideal-camera simulator."""
    setup = kinematic_setup(scenario, activation=activation)
    desired = scenario.desired_pose()
    result = simulate(setup, desired, scenario.initial_pose())
    h = result.history
    assert h is not None, "simulate keeps the history by default"
    T = h.T_part_camera[:, 0]
    trace = Trace(h.time, h.Omega[:, 0], h.V_h[:, 0] + h.V_l[:, 0], h.errors.orientation[:, 0],
                  h.errors.image[:, 0], h.errors.laser_px[:, 0], junction_pixels(T, setup.lines, setup.camera),
                  T[:, :3, 3], image_segments(T[0], setup.lines, setup.camera),
                  image_segments(desired, setup.lines, setup.camera), setup.camera.width, setup.camera.height)
    row = Row(str(result.status[0]), int(result.steps[0]), int(result.steps[0]) * setup.dt,
              float(result.translation_error_m[0]), float(np.degrees(result.rotation_error_rad[0])),
              float(result.errors.laser_px[0]), float(np.abs(h.screw[:, 0, 3:]).max()), *bounds(result.accuracy))
    return trace, row


def cell_trace(scenario: Scenario, activation: str | None) -> tuple[Trace, Row]:
    """Run in the MuJoCo cell from rendered images."""
    from vs_lines.loop.run_cell import teach_and_servo
    from vs_lines.plants.cell_recording import vision_segments

    loop = cell_loop(scenario, activation=activation)
    steps: list = []
    result, teaching, config = teach_and_servo(scenario, loop, on_step=steps.append)
    T_part_world = inverse(config.part.T_world_part)
    taught = teaching.vision
    first = steps[0].vision
    trace = Trace(
        np.array([s.time for s in steps]), np.array([s.command.Omega for s in steps]),
        np.array([s.command.V_h + s.command.V_l for s in steps]),
        np.array([float(s.errors.orientation) for s in steps]), np.array([float(s.errors.image) for s in steps]),
        np.array([float(s.errors.laser_px) for s in steps]), np.array([s.vision.junction_px for s in steps]),
        np.array([(T_part_world @ s.T_world_camera)[:3, 3] for s in steps]),
        vision_segments(first.lines_px, first.junction_px, first.lengths_px),
        vision_segments(taught.lines_px, taught.junction_px, taught.lengths_px),
        config.camera.width, config.camera.height)
    row = Row(result.status, result.steps, result.steps * loop.dt, result.translation_error_m,
              float(np.degrees(result.rotation_error_rad)), float(result.errors.laser_px), result.max_abs_omega,
              *bounds(result.accuracy))
    return trace, row


def plot_controls(trace: Trace, title: str, path: Path) -> None:
    """Ω (eq 43) and V = V_h + V_l (eqs 49, 53) over time, as Figures 8, 11, 16, 18, 21."""
    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    for i, axis in enumerate(AXES):
        left.plot(trace.time, trace.Omega[:, i], label=f"Ω_{axis}")
        right.plot(trace.time, trace.V[:, i], label=f"V_{axis}")
    left.set(title="rotation control Ω [rad/s]", xlabel="t [s]")
    right.set(title="translation control V [m/s]", xlabel="t [s]")
    for ax in (left, right):
        ax.legend(), ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_errors(trace: Trace, title: str, path: Path) -> None:
    """Σ‖u−u*‖ (solid), Σ‖h−h*‖ (dotted) and |s−s*| (dashed, px), as Figures 9, 12, 17, 19, 22."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 3.6), constrained_layout=True)
    ax.semilogy(trace.time, trace.orientation, "-", label="orientation Σ‖u−u*‖")
    ax.semilogy(trace.time, trace.image, ":", label="image Σ‖h−h*‖")
    ax.semilogy(trace.time, trace.laser_px, "--", label="laser |s−s*| [px]")
    floor = min(np.nanmin(values[values > 0]) for values in (trace.orientation, trace.image, trace.laser_px))
    ax.set(xlabel="t [s]", ylim=(max(1e-10, floor / 3), None))
    fig.suptitle(title, fontsize=9)
    ax.legend(), ax.grid(alpha=0.3, which="both")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_trajectories(trace: Trace, title: str, path: Path) -> None:
    """The trihedron in the image (start, taught, junction path) and the camera in 3D, as Figures 10, 13, 17,
    19, 22."""
    plt = pyplot()
    fig = plt.figure(figsize=(10, 4.2), constrained_layout=True)
    image = fig.add_subplot(1, 2, 1)
    for segments, style, label in ((trace.start_segments, ":", "start"), (trace.taught_segments, "-", "taught")):
        for i, segment in enumerate(segments):
            image.plot(segment[:, 0], segment[:, 1], style, color=f"C{i}", label=label if i == 0 else None)
    image.plot(trace.junction_px[:, 0], trace.junction_px[:, 1], "k-", lw=1, label="junction path")
    image.set(xlim=(0, trace.width), ylim=(trace.height, 0), aspect="equal", title="image [px]")
    image.legend(loc="lower right", fontsize=8)
    space = fig.add_subplot(1, 2, 2, projection="3d")
    part = orthogonal_trihedron()
    for i, (start, end) in enumerate(zip(part.starts, part.ends, strict=True)):
        space.plot(*np.stack([start, end]).T, color=f"C{i}", lw=3)
    space.plot(*trace.positions.T, "k-", lw=1)
    space.scatter(*trace.positions[0], color="k", marker="o", label="start")
    space.scatter(*trace.positions[-1], color="r", marker="*", s=80, label="end")
    space.set(title="camera path, part frame [m]", xlabel="x", ylabel="y", zlabel="z")
    space.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def pyplot() -> Any:
    """matplotlib's pyplot, without a display (imported only to draw: the tables need no matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def table(records: list[dict[str, Any]]) -> str:
    """The results table (Markdown) of the raw records, stamped with where they came from."""
    rows = [HEADER, "|" + "---|" * 11]
    for r in records:
        rows.append(f"| {r['scenario']} | {r['sim']} | {r['activation']} | {r['paper']} | {r['status']} | "
                    f"{r['steps']} | {r['sim_time_s']:.2f} | {r['translation_error_m']:.1e} "
                    f"({r['bound_translation_m']:.1e}) | {r['rotation_error_deg']:.1e} "
                    f"({r['bound_rotation_deg']:.1e}) | {r['laser_error_px']:.1e} | {r['max_omega']:.3g} |")
    stamps = sorted({r["stamp"] for r in records})
    return "\n".join(rows) + (f"\n\nMeasured by `scripts/reproduce_paper.py` ({'; '.join(stamps)}). The stated "
                               "bound is each run's own 95 % bound on its error, from what it measured "
                               "(`docs/accuracy.md`).\n")


def with_table(readme: str, text: str) -> str:
    """The README with ``text`` between its results markers."""
    return between_markers(readme, BEGIN, END, text, str(README))


def tables(out: Path) -> dict[Path, str]:
    """Each file a table goes into and its text, from ``out``/results.jsonl."""
    records = [json.loads(line) for line in (out / "results.jsonl").read_text(encoding="utf-8").splitlines()]
    text = table(records)
    return {out / "results.md": text, README: with_table(README.read_text(encoding="utf-8"), text)}


def run(out: Path, sim: str) -> None:
    """Every run: its figures and its raw record."""
    runs: list[tuple[str, str | None, str, str]] = [(name, act, figs, plants.KINEMATIC)
                                                     for name, act, figs in SIMULATION]
    runs += [(name, act, figs, sim) for name, act, figs in EXPERIMENTS]
    records = []
    when = stamp()
    for name, activation, figures, plant in runs:
        scenario = load_scenario(name)
        trace, row = (kinematic_trace if plants.plant(plant).batched else cell_trace)(scenario, activation)
        mode = activation or scenario.values["control"]["activation"]
        label = f"{name}-{mode}-{plant}"
        title = f"{name}, {mode} activation ({plant}) — cf. the paper's {figures}"
        plot_controls(trace, title, out / f"{label}-controls.png")
        plot_errors(trace, title, out / f"{label}-errors.png")
        plot_trajectories(trace, title, out / f"{label}-trajectories.png")
        records.append({"scenario": name, "sim": plant, "activation": mode, "paper": figures, **row._asdict(),
                        "stamp": when})
        write_text(out / "results.jsonl", "".join(json.dumps(r) + "\n" for r in records))
        print(table(records[-1:]).splitlines()[2], flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "figures", help="output folder")
    parser.add_argument("--sim", choices=plants.choices("run"), default=plants.default("run"),
                        help="plant of the experiments (the simulation figures are always kinematic)")
    action = parser.add_mutually_exclusive_group()
    action.add_argument("--tables", action="store_true", help="only write the tables from results.jsonl")
    action.add_argument("--check", action="store_true", help="exit 1 if a committed table differs from results.jsonl's")
    args = parser.parse_args()
    if args.check:
        stale = [str(file) for file, text in tables(args.out).items() if file.read_text(encoding="utf-8") != text]
        for name in stale:
            print(f"{name}: not what scripts/reproduce_paper.py makes of results.jsonl; run it with --tables",
                  file=sys.stderr)
        return 1 if stale else 0
    if not args.tables:
        args.out.mkdir(parents=True, exist_ok=True)
        run(args.out, args.sim)
    for path, text in tables(args.out).items():
        write_text(path, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
