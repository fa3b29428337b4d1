"""Region of attraction of each law: converged fraction over the initial rotation angle × translation, with and
without image borders, in the ideal-camera simulator; writes ``docs/comparison/region-of-attraction.png`` and
a markdown table beside it.

Each cell of the grid draws ``--samples`` starts (seeded): a rotation of exactly that angle about a uniform
axis and a translation of exactly that length in a uniform direction, both in the desired camera frame, from
``complex``'s taught pose. A start counts only if the camera is inside the trihedron's octant and, with
borders, sees every line and the junction; cells with no valid start are grey. A 5-DoF law (line IBVS) counts
as converged when its own features have (its depth along u_l stays free). Needs matplotlib (``.[figures]``).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from vs_lines.config.scenario import load_scenario
from vs_lines.geometry.se3 import make_pose, so3_exp
from vs_lines.kinematic.observe import observe
from vs_lines.loop.setups import kinematic_setup
from vs_lines.plants.kinematic_run import KinematicSetup, simulate

LAWS = ("plucker", "plucker-visible", "line-ibvs", "line-ibvs-laser", "point-ibvs", "pbvs")
ANGLES_DEG = np.arange(0.0, 180.0, 20.0)
TRANSLATIONS_M = np.array([0.05, 0.1, 0.15, 0.2, 0.25, 0.3])


def starts(setup: KinematicSetup, T_desired: np.ndarray, samples: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Start poses (A, T, S, 4, 4) over the grid and which are valid (A, T, S)."""
    rng = np.random.default_rng(seed)
    shape = (len(ANGLES_DEG), len(TRANSLATIONS_M), samples)
    axes = rng.normal(size=shape + (3,))
    directions = rng.normal(size=shape + (3,))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    angles = np.radians(ANGLES_DEG)[:, None, None, None]
    offsets = make_pose(so3_exp(axes * angles), directions * TRANSLATIONS_M[None, :, None, None])
    T = T_desired @ offsets
    inside = (T[..., :3, 3] > 0).all(-1)
    seen = observe(T.reshape(-1, 4, 4), setup.lines, setup.camera, setup.laser, None).in_view.reshape(shape)
    return T, inside & seen


def converged_fraction(law: str, unbounded: bool, samples: int, seed: int) -> np.ndarray:
    """(A, T) converged fraction over the valid starts of each cell (NaN where none is valid)."""
    scenario = load_scenario("complex")
    setup = kinematic_setup(scenario, controller=law)
    if unbounded:
        setup = dataclasses.replace(setup, camera=dataclasses.replace(setup.camera, unbounded=True))
    T_desired = scenario.desired_pose()
    T, valid = starts(setup, T_desired, samples, seed)
    result = simulate(setup, T_desired, T[valid], keep_history=False)
    ok = np.zeros(valid.shape)
    ok[valid] = np.asarray(result.status == "converged", dtype=float)
    count = valid.sum(-1)
    with np.errstate(invalid="ignore"):
        return np.where(count > 0, ok.sum(-1) / np.maximum(count, 1), np.nan)


def plot(fractions: dict[tuple[str, bool], np.ndarray], path: Path) -> None:
    """One heat map per law and border setting."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(LAWS), figsize=(3.1 * len(LAWS), 6.4), sharex=True, sharey=True,
                             constrained_layout=True)
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("0.8")
    image = None
    for col, law in enumerate(LAWS):
        for row, unbounded in enumerate((False, True)):
            ax = axes[row, col]
            image = ax.imshow(np.ma.masked_invalid(fractions[law, unbounded]).T, origin="lower", vmin=0, vmax=1,
                              cmap=cmap, aspect="auto",
                              extent=(ANGLES_DEG[0] - 10, ANGLES_DEG[-1] + 10, 0.025, 0.325))
            ax.set_title(f"{law}\n{'no borders' if unbounded else '640×480 borders'}", fontsize=9)
            if row == 1:
                ax.set_xlabel("initial rotation [°]")
            if col == 0:
                ax.set_ylabel("initial translation [m]")
    fig.colorbar(image, ax=axes, shrink=0.8, label="converged fraction")
    fig.savefig(path, dpi=110)


def table(fractions: dict[tuple[str, bool], np.ndarray]) -> list[str]:
    """Markdown: per law and border setting, the converged fraction per rotation angle (all translations)."""
    header = "| law | borders | " + " | ".join(f"{a:.0f}°" for a in ANGLES_DEG) + " |"
    lines = [header, "|" + "---|" * (len(ANGLES_DEG) + 2)]
    for law in LAWS:
        for unbounded in (False, True):
            grid = fractions[law, unbounded]
            seen = np.isfinite(grid).sum(1)
            by_angle = np.where(seen > 0, np.nansum(grid, 1) / np.maximum(seen, 1), np.nan)  # no warning when none
            cells = " | ".join("–" if np.isnan(v) else f"{100 * v:.0f} %" for v in by_angle)
            lines.append(f"| {law} | {'none' if unbounded else '640×480'} | {cells} |")
    return lines


def main() -> None:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20, help="starts per grid cell (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("docs/comparison"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    fractions = {}
    for law in LAWS:
        for unbounded in (False, True):
            fractions[law, unbounded] = converged_fraction(law, unbounded, args.samples, args.seed)
            print(f"{law:16s} {'no borders' if unbounded else 'borders   '} "
                  f"{100 * np.nanmean(fractions[law, unbounded]):.1f} % of the grid", flush=True)
    plot(fractions, args.out / "region-of-attraction.png")
    text = ["# Region of attraction (kinematic, `complex`'s taught pose)", "",
            f"Converged fraction per initial rotation angle, over translations {TRANSLATIONS_M[0]}–"
            f"{TRANSLATIONS_M[-1]} m, {args.samples} seeded starts per cell (`scripts/region_of_attraction.py`).",
            "", *table(fractions), "", "![region of attraction](region-of-attraction.png)", ""]
    (args.out / "region-of-attraction.md").write_text("\n".join(text), encoding="utf-8")
    print("\n".join(text))


if __name__ == "__main__":
    main()
