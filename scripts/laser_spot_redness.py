"""How red the laser spot is where the servo looks for it: at a scenario's taught pose, at its start, and backed
off along the taught view line, under a camera preset and a scene; beside the spot's peak redness R − max(G, B),
the band around the learned laser line it is searched in (its median, robust spread and largest value off the
spot) and the reddest thing off the band. The figures behind vs_lines/vision/spot.py's dim-spot search.

    python scripts/laser_spot_redness.py --scenario complex --imaging harsh --scene shop
"""

from __future__ import annotations

import argparse
import json
import os

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from vs_lines.config.scenario import load_scenario  # noqa: E402
from vs_lines.control.laws import law_spec  # noqa: E402
from vs_lines.loop.setups import cell_config, cell_loop  # noqa: E402
from vs_lines.plants import cell_run  # noqa: E402
from vs_lines.vision.spot import BAND_PX, laser_band, redness  # noqa: E402


def redness_at(session: cell_run.CellSession, image: np.ndarray, spot_px: np.ndarray) -> dict[str, float | bool]:
    """The spot's and the band's redness in ``image`` (the spot at ``spot_px`` in ideal pixels, NaN: unseen)."""
    tracker = session.tracker
    r = redness(image).astype(float)
    band = laser_band(r.shape, tracker.laser_line, tracker.lens) > 0
    spot = np.zeros_like(band)
    if np.all(np.isfinite(spot_px)):
        x, y = (tracker.lens.to_image(*spot_px) if tracker.lens is not None else spot_px)
        yy, xx = np.mgrid[0:r.shape[0], 0:r.shape[1]]
        spot = (xx - x) ** 2 + (yy - y) ** 2 <= 12**2
    off = r[band & ~spot]
    median = float(np.median(off))
    return {"spot_seen": bool(spot.any()), "spot_peak": float(r[spot].max()) if spot.any() else None,
            "band_median": median, "band_spread": float(1.4826 * np.median(np.abs(off - median))),
            "band_max_off_spot": float(off.max()), "off_band_max": float(r[~band].max())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default="complex")
    parser.add_argument("--imaging", default="harsh")
    parser.add_argument("--scene", default="shop")
    parser.add_argument("--back", type=float, nargs="*", default=[0.1, 0.2, 0.29, 0.35],
                        help="distances [m] backed off the taught pose along its view line")
    args = parser.parse_args()
    scenario = load_scenario(args.scenario).replace(imaging=args.imaging, scene=args.scene)
    loop = cell_loop(scenario, None, None, None, law_spec("plucker"), 0)
    config = cell_config(scenario)
    session = cell_run.open_session(config, loop.profile, loop.imaging, loop.calibration, loop.render_ahead)
    T_part = config.part.T_world_part
    taught = cell_run.teach(session, T_part @ scenario.desired_pose())
    views = {"taught": T_part @ scenario.desired_pose(), "start": T_part @ scenario.initial_pose()}
    for back in args.back:
        T = views["taught"].copy()
        T[:3, 3] -= back * T[:3, 2]
        views[f"backed off {back} m"] = T
    rows = {"band_px": BAND_PX, "scenario": args.scenario, "imaging": args.imaging, "scene": args.scene}
    for name, T in views.items():
        cell_run.go_to(session, T, taught.q)
        for _ in range(session.camera.delay + 2):  # the frames in flight, then one tracked
            image, result = cell_run.measure(session)
        rows[name] = {"status": result.status.value, **redness_at(session, image, result.spot_px)}
    session.renderer.close()
    print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
