"""How the laser mount and the working distance set the depth accuracy in the cell (issue: depth accuracy).

The laser spot moves k = f·b/z² · g pixels per metre of depth (eq 51; f the focal length [px], b the
baseline [m], z the spot's depth [m], g the plate's obliquity: 0.8–1.3 here), so a spot measured to σ_s px
gives the depth along the junction's view line u_l to σ_z = σ_s / k. Each point of the figure is a servo run
in the MuJoCo cell from rendered images (the default render, ideal camera, clean cell) from 4 cm off the taught
pose: its final error along u_l (depth), across u_l (lateral) and the prediction floor_s / k from what that
run's teaching measured (the laser's noise floor and k). Left: the baseline at 0.5 m, the tilt chosen so
that the spot sits 40 px beside the junction; right: the distance at the default mount.

    python scripts/laser_mount.py [--out docs/figures/laser-mount.png] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported: it picks its GL backend then

import numpy as np

from vs_lines import settings
from vs_lines.config.scenario import scenario_from_dict
from vs_lines.errors import VsLinesError
from vs_lines.geometry.camera import intrinsics
from vs_lines.loop.run_cell import teach_and_servo
from vs_lines.loop.setups import cell_loop

SPOT_OFFSET_PX = 40.0  #: where the spot sits beside the junction at the taught distance [px]
BASELINES_M = (0.03, 0.06, 0.10, 0.15)
DISTANCES_M = (0.4, 0.5, 0.6, 0.7, 0.9)
START_M = (0.03, -0.02, 0.02)  #: the initial offset in the taught camera frame [m]


def tilt_for(baseline_m: float, distance_m: float, focal_px: float) -> float:
    """The tilt [deg] that puts the spot ``SPOT_OFFSET_PX`` beside the optical axis at ``distance_m``:
    x = f (b/z − tan θ)."""
    return math.degrees(math.atan(baseline_m / distance_m - SPOT_OFFSET_PX / focal_px))


def run(baseline_m: float, tilt_deg: float, distance_m: float) -> dict[str, float]:
    """One servo run; the final error along and across the junction's view line [mm], k, the laser floor."""
    scenario = scenario_from_dict({
        "name": f"mount-b{baseline_m}-z{distance_m}",
        "desired": {"distance": distance_m, "view_direction": [-1.0, -1.0, -1.0], "up": [0.0, 0.0, 1.0]},
        "initial": {"translation": list(START_M), "rotation_vector": [0.0, 0.0, 0.0]},
        "laser": {"baseline": baseline_m, "tilt_deg": tilt_deg},
    })
    poses: list[np.ndarray] = []
    outcome = teach_and_servo(scenario, cell_loop(scenario),
                              on_step=lambda step: poses.append(step.T_world_camera))
    taught, final = outcome.teaching.T_world_camera, poses[-1]
    offset = taught[:3, :3].T @ (final[:3, 3] - taught[:3, 3])  # in the taught camera frame [m]
    junction = outcome.teaching.desired.junction  # the view line u_l (unit, camera frame)
    along = float(offset @ junction)
    return {"baseline_m": baseline_m, "tilt_deg": tilt_deg, "distance_m": distance_m,
            "status": outcome.result.status, "k_px_per_m": abs(outcome.teaching.k),
            "laser_floor_px": outcome.teaching.floor.laser_px,
            "depth_error_mm": 1e3 * abs(along),
            "lateral_error_mm": 1e3 * float(np.linalg.norm(offset - along * junction)),
            "predicted_mm": 1e3 * outcome.teaching.floor.laser_px / abs(outcome.teaching.k),
            "rotation_error_deg": math.degrees(outcome.result.rotation_error_rad)}


def plot(rows: list[dict[str, float]], out: Path, untaught: list[tuple[str, float]]) -> None:
    """Two panels: the errors against the baseline and against the distance; ``untaught`` (series, x) are
    noted where teaching could not learn the laser."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for ax, key, series, label in ((axes[0], "baseline_m", "baselines", "laser baseline b [m] (z = 0.5 m)"),
                                   (axes[1], "distance_m", "distances",
                                    f"taught distance z [m] (default mount: b = {settings.LASER_BASELINE_M.default} m, "
                                    f"{settings.LASER_TILT_DEG.default:g}°)")):
        chosen = sorted((r for r in rows if r["series"] == series), key=lambda r: r[key])
        x = [r[key] for r in chosen]
        ax.plot(x, [r["predicted_mm"] for r in chosen], "k--", label="laser floor / k (predicted)")
        ax.plot(x, [r["depth_error_mm"] for r in chosen], "o-", label="final depth error (along u_l)")
        ax.plot(x, [r["lateral_error_mm"] for r in chosen], "s-", label="final lateral error (across u_l)")
        for r in chosen:
            ax.annotate(f"k={r['k_px_per_m']:.0f}", (r[key], r["predicted_mm"]), textcoords="offset points",
                        xytext=(4, 6), fontsize=8)
        for _, x_untaught in (u for u in untaught if u[0] == series):
            ax.axvline(x_untaught, color="tab:red", lw=0.8, ls=":")
            ax.annotate(f"{x_untaught:g}: not taught\n(spot spread < 1 px)", (x_untaught, 0.5),
                        xycoords=("data", "axes fraction"), ha="right", fontsize=8, color="tab:red")
        ax.set_xlabel(label)
        ax.set_ylabel("error [mm]")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].axvline(settings.LASER_BASELINE_M.default, color="grey", lw=0.8)
    axes[0].legend(fontsize=8)
    fig.suptitle("Depth from the laser spot in the cell: σ_z = σ_s z² / (f b)")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/figures/laser-mount.png"))
    parser.add_argument("--json", action="store_true", help="print every run as one JSON line")
    args = parser.parse_args()
    focal = float(intrinsics(settings.FOVY_DEG.default, settings.WIDTH_PX.default, settings.HEIGHT_PX.default)[1, 1])
    jobs = [("baselines", b, tilt_for(b, 0.5, focal), 0.5) for b in BASELINES_M]
    jobs += [("distances", settings.LASER_BASELINE_M.default, settings.LASER_TILT_DEG.default, z)
             for z in DISTANCES_M]
    rows, untaught = [], []
    for index, (series, b, tilt, z) in enumerate(jobs, 1):
        try:
            row = {"series": series, **run(b, tilt, z)}
        except VsLinesError as exc:  # teaching cannot learn the laser from there: say so, plot the others
            print(f"[{index}/{len(jobs)}] b={b:.2f} m tilt={tilt:.1f}° z={z:.2f} m: not taught: {exc}", flush=True)
            untaught.append((series, b if series == "baselines" else z))
            continue
        rows.append(row)
        print(f"[{index}/{len(jobs)}] b={b:.2f} m tilt={tilt:.1f}° z={z:.2f} m: {row['status']}, "
              f"k={row['k_px_per_m']:.0f} px/m, depth {row['depth_error_mm']:.3f} mm "
              f"(predicted {row['predicted_mm']:.3f}), lateral {row['lateral_error_mm']:.3f} mm", flush=True)
        if args.json:
            print(json.dumps(row))
    plot(rows, args.out, untaught)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
