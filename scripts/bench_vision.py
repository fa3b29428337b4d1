"""Benchmark the vision pipeline on rendered cell images against ground truth: detection and tracking times
per 640×480 frame, accuracy medians (h_i, image line distance, u_i, laser spot), identity swaps, the error
growth under sensor noise and illumination changes, and the same figures per camera preset (``--imaging``:
noise, defocus, lens distortion undone by the vision, JPEG; latency is the loop's, not the vision's, and is
left out), per ``[scene]`` preset (``--scene clean --scene shop``). ``--json`` prints one JSON object as the
last line (with several scenes, the first one's figures and ``scenes``: every scene's). Lines and spot are
compared in ideal (undistorted) pixels, where the vision reports them.

Detection runs from scratch on random IK views (the trihedron in view); tracking follows smooth joint paths
(closed-loop-like sequences). Timings are medians [ms] of single calls on this machine's CPU.
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported: it picks its GL backend then

import cv2
import numpy as np

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.geometry import project
from vs_lines.model.arm import READY_Q
from vs_lines.model.imaging import PRESET, Imaging
from vs_lines.model.scenery import PRESETS, scene_preset
from vs_lines.plants.cell_camera import Camera
from vs_lines.plants.cell_imaging import form_image
from vs_lines.vision import Status, Tracker, VisionResult

NOISE = [(0.0, 1.0), (2.0, 1.0), (5.0, 1.0), (0.0, 0.8), (0.0, 1.2), (5.0, 0.8), (5.0, 1.2)]  # (σ, gain)


def truth_of(cell: vc.Cell, K: np.ndarray) -> dict[str, np.ndarray]:
    """Ground-truth h, u (3, 3), junction and far ends [px], spot [px] at the cell's state."""
    gt = vc.ground_truth(cell)
    hit = np.full(3, np.nan) if gt.laser_hit_camera is None else gt.laser_hit_camera
    return {"h": np.array([e.h for e in gt.edges]), "u": np.array([e.u for e in gt.edges]),
            "junction": project(K, gt.junction), "ends": project(K, gt.edge_ends), "spot": project(K, hit)}


def in_view(truth: dict[str, np.ndarray], width: int, height: int) -> bool:
    """Junction 60 px inside the image, each edge ≥ 90 px in view, the spot seen."""
    j = truth["junction"]
    if not (60 < j[0] < width - 60 and 60 < j[1] < height - 60 and np.all(np.isfinite(truth["spot"]))):
        return False
    t = np.linspace(0.0, 1.0, 200)[:, None]
    for end in truth["ends"]:
        p = j + t * (end - j)
        inside = (p[:, 0] > 2) & (p[:, 0] < width - 3) & (p[:, 1] > 2) & (p[:, 1] < height - 3)
        if inside.mean() * np.linalg.norm(end - j) < 90:
            return False
    return True


def random_views(cell: vc.Cell, robot: vr.RobotModel, K: np.ndarray, count: int, rng: np.random.Generator) -> list:
    """Joint positions of ``count`` reachable views 0.35–0.8 m from the junction, trihedron in view."""
    width, height = cell.config.camera.width, cell.config.camera.height
    views: list[np.ndarray] = []
    while len(views) < count:
        view = np.array([-1.0, -1.0, -1.0]) + rng.normal(scale=0.25, size=3)
        up = np.array([0.0, 0.0, 1.0]) + rng.normal(scale=0.6, size=3)
        try:
            q = vr.solve_ik(robot, vc.view_of_part(cell.config, rng.uniform(0.35, 0.8), view, up), READY_Q)
        except (vr.UnreachableError, ValueError):
            continue
        vc.set_joint_positions(cell, q)
        if in_view(truth_of(cell, K), width, height):
            views.append(q)
    return views


def errors(result: VisionResult, truth: dict[str, np.ndarray], shape: tuple[int, int]) -> dict[str, np.ndarray]:
    """Per-line errors: h, u [deg], line distance [px] (mean over the visible true edge), spot [px], swap."""
    angle = lambda a, b: np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", a, b), -1, 1)))  # noqa: E731
    height, width = shape
    distances = []
    for k in range(3):
        p = truth["junction"] + np.linspace(0, 1, 200)[:, None] * (truth["ends"][k] - truth["junction"])
        p = p[(p[:, 0] >= 0) & (p[:, 0] <= width - 1) & (p[:, 1] >= 0) & (p[:, 1] <= height - 1)]
        distances.append(np.mean(np.abs(p @ result.lines_px[k, :2] + result.lines_px[k, 2])))
    return {"h": angle(result.features.h, truth["h"]), "u": angle(result.features.u, truth["u"]),
            "line": np.array(distances), "spot": np.atleast_1d(np.linalg.norm(result.spot_px - truth["spot"])),
            "swap": np.atleast_1d(np.any(np.einsum("ij,ij->i", result.features.h, truth["h"]) < 0.9))}


def summary(records: list[dict[str, np.ndarray]]) -> dict[str, float]:
    """Medians (and 95th percentiles of h) over all frames and lines."""
    if not records:
        return {}
    join = {key: np.concatenate([r[key] for r in records]) for key in records[0]}
    return {"h_error_deg": float(np.nanmedian(join["h"])), "line_distance_px": float(np.nanmedian(join["line"])),
            "u_error_deg": float(np.nanmedian(join["u"])), "spot_error_px": float(np.nanmedian(join["spot"])),
            "h_error_deg_p95": float(np.nanpercentile(join["h"], 95)),
            "u_error_deg_p95": float(np.nanpercentile(join["u"], 95)), "identity_swaps": int(join["swap"].sum())}


def degrade(frames: list[tuple[np.ndarray, dict]], sigma: float, gain: float, seed: int) -> list[np.ndarray]:
    """The frames with the camera's noise (σ at mid-grey, shot + read) and exposure ``gain``."""
    rng, imaging = np.random.default_rng(seed), Imaging(noise_sigma=sigma, exposure=gain)
    return [form_image(image, imaging, None, rng) for image, _ in frames]


def run_sequences(frames: list[tuple[np.ndarray, dict]], degraded: list[np.ndarray], starts: set[int],
                  make_tracker: object, repeats: int = 1) -> tuple[list, list[float], list[float], int]:
    """Track the ``degraded`` frames (a new ``make_tracker()`` at each index in ``starts``) ``repeats`` times
    against the truth of ``frames``: error records and the number of frames not measured although the
    trihedron was in view (:func:`in_view`), both from the first pass (every pass gives the same), and the wall
    and CPU (thread) times [ms] of TRACKED frames of all passes (the others were detected). This machine's
    speed drifts by up to 2× over seconds: pooling passes steadies the median."""
    records: list[dict[str, np.ndarray]] = []
    times: list[float] = []
    cpu: list[float] = []
    lost = 0
    for repeat in range(repeats):
        tracker = make_tracker()
        for index, ((image, truth), frame) in enumerate(zip(frames, degraded, strict=True)):
            if index in starts:
                tracker = make_tracker()
            start, start_cpu = time.perf_counter_ns(), time.thread_time_ns()
            result = tracker.track(frame)
            elapsed = (time.perf_counter_ns() - start) * 1e-6
            elapsed_cpu = (time.thread_time_ns() - start_cpu) * 1e-6
            if result.status is Status.TRACKED:
                times.append(elapsed)
                cpu.append(elapsed_cpu)
            if repeat > 0:
                continue
            if result.ok:
                records.append(errors(result, truth, image.shape[:2]))
            elif in_view(truth, image.shape[1], image.shape[0]):  # a miss; out of view it is right to say so
                lost += 1
    return records, times, cpu, lost


def reference_ms(image: np.ndarray, repeats: int = 15) -> dict[str, float]:
    """This machine's speed now: median times [ms] of a full-frame LSD and HoughLinesP (Canny included) on
    ``image``, the yardsticks the timing goals were set against."""
    grey = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    lsd = cv2.createLineSegmentDetector()
    hough = lambda: cv2.HoughLinesP(cv2.Canny(grey, 50, 150), 1, np.pi / 180, 60, None, 30, 5)  # noqa: E731
    out = {}
    for name, function in (("lsd_full_frame_ms", lambda: lsd.detect(grey)), ("hough_lines_p_ms", hough)):
        samples = []
        for _ in range(repeats):
            start = time.perf_counter_ns()
            function()
            samples.append((time.perf_counter_ns() - start) * 1e-6)
        out[name] = float(np.median(samples))
    return out


def condition_row(frames: list[tuple[np.ndarray, dict]], degraded: list[np.ndarray], starts: set[int],
                  make_tracker: object, repeats: int) -> dict[str, object]:
    """One condition's figures over the tracked paths: frames tracked, detected, missed (in view but not
    measured), out of view, tracking times [ms] and the accuracy :func:`summary`."""
    records, times, cpu, lost = run_sequences(frames, degraded, starts, make_tracker, repeats)
    tracked = len(times) // repeats
    return {"frames": len(frames), "not_measured": lost, "out_of_view": len(frames) - len(records) - lost,
            "tracked": tracked, "detected": len(records) - tracked,
            "track_ms": float(np.median(times)) if times else None,
            "track_cpu_ms": float(np.median(cpu)) if cpu else None, "_records": records, **summary(records)}


def imaging_rows(cell: vc.Cell, K: np.ndarray, paths: list[np.ndarray], starts: set[int], views: list[np.ndarray],
                 presets: list[str], seed: int, repeats: int) -> list[dict[str, object]]:
    """Per camera preset (latency left out: it is the loop's): the tracking figures over the paths' joint
    positions ``paths``, and how many of the detection ``views`` are detected, with their accuracy."""
    rows = []
    for preset in presets:
        imaging = Imaging.from_preset(preset, seed, latency_cycles=0)
        camera = Camera(cell, "quality", imaging, render_ahead=False)  # each frame of the pose just set
        formed: list[tuple[np.ndarray, dict]] = []
        for q in list(views) + list(paths):
            vc.set_joint_positions(cell, q)
            formed.append((camera.frame(), truth_of(cell, K)))
        camera.close()
        detected = []
        for image, truth in formed[:len(views)]:
            result = Tracker(K, distortion=imaging.distortion).track(image)
            if result.ok:
                detected.append(errors(result, truth, image.shape[:2]))
        tracked = formed[len(views):]
        row = condition_row(tracked, [image for image, _ in tracked], starts,
                            lambda lens=imaging.distortion: Tracker(K, distortion=lens), repeats)
        row.pop("_records")
        rows.append({"imaging": preset, **row,
                     "detection": {"views": len(views), "found": len(detected), **summary(detected)}})
    return rows


def measure_scene(scene: str, args: argparse.Namespace) -> dict[str, object]:
    """The figures of one cell (one ``[scene]`` preset): detection on random views, tracking along smooth paths
    under each noise condition of :data:`NOISE` and each camera preset, this machine's reference timings."""
    rng = np.random.default_rng(args.seed)
    # offscreen: room for the wide renders a distorting lens samples
    config = vc.CellConfig(offscreen=(1024, 768), scene=scene_preset(scene))
    cell, robot = vc.make_cell(config), vr.load_robot(config.rig)
    K, renderer = vc.camera_intrinsics(cell), vc.make_renderer(cell, profile="quality")

    detect_records, detect_ms, detect_missed = [], [], 0
    views = random_views(cell, robot, K, args.views, rng)
    for q in views:
        vc.set_joint_positions(cell, q)
        image, truth = renderer.render().copy(), truth_of(cell, K)
        tracker = Tracker(K)
        start = time.perf_counter_ns()
        result = tracker.track(image)
        detect_ms.append((time.perf_counter_ns() - start) * 1e-6)
        if result.ok:
            detect_records.append(errors(result, truth, image.shape[:2]))
        else:
            detect_missed += 1

    ends = random_views(cell, robot, K, 2 * args.paths, rng)
    frames: list[tuple[np.ndarray, dict]] = []
    paths: list[np.ndarray] = []
    starts: set[int] = set()
    for q0, q1 in zip(ends[::2], ends[1::2], strict=True):
        starts.add(len(frames))
        for s in 0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, args.frames)):
            paths.append(q0 + s * (q1 - q0))
            vc.set_joint_positions(cell, paths[-1])
            frames.append((renderer.render().copy(), truth_of(cell, K)))
    renderer.close()

    noise, track_records = [], []
    for sigma, gain in NOISE[:1] if args.no_noise else NOISE:
        row = condition_row(frames, degrade(frames, sigma, gain, args.seed), starts, lambda: Tracker(K), args.repeats)
        records = row.pop("_records")
        if (sigma, gain) == (0.0, 1.0):
            track_records = records
        noise.append({"sigma": sigma, "gain": gain, **row})
    imaging = imaging_rows(cell, K, paths, starts, views, args.imaging or list(PRESET.choices), args.seed,
                           args.repeats)
    clean = noise[0]
    reference = reference_ms(frames[0][0])
    track_ms = clean["track_ms"]
    return {
        "scene": scene,
        "track_ms": track_ms, "track_cpu_ms": clean["track_cpu_ms"], "detect_ms": float(np.median(detect_ms)),
        "detect_ms_max": float(np.max(detect_ms)), **summary(detect_records + track_records),
        "detection": {"views": args.views, "found": len(detect_records), "missed": detect_missed,
                      **summary(detect_records)},
        "tracking": {"frames": len(frames), "paths": len(starts), "tracked": clean["tracked"],
                     "detected": clean["detected"], "not_measured": clean["not_measured"],
                     "out_of_view": clean["out_of_view"], **summary(track_records)},
        "noise": noise, "imaging": imaging, "reference": reference,
        # tracking time over a full-frame LSD's, measured in the same run: comparable across machines and loads
        "track_per_lsd": track_ms / reference["lsd_full_frame_ms"] if track_ms is not None else None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=50, help="random views for detection")
    parser.add_argument("--paths", type=int, default=6, help="smooth joint paths for tracking")
    parser.add_argument("--frames", type=int, default=40, help="frames per path")
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--repeats", type=int, default=5, help="tracking passes over each condition's frames")
    parser.add_argument("--imaging", action="append", choices=PRESET.choices,
                        help="camera preset to bench; repeat for several (default: all)")
    parser.add_argument("--no-noise", action="store_true", help="skip the noise and exposure conditions")
    parser.add_argument("--scene", action="append", choices=PRESETS,
                        help="[scene] preset of the cell; repeat for several (default: clean)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON on the last line")
    args = parser.parse_args()
    by_scene = {}
    for preset in args.scene or ["clean"]:
        figures = measure_scene(preset, args)
        by_scene[preset] = figures
        if not args.json:
            nan = float("nan")
            for row in figures["noise"] + figures["imaging"]:  # type: ignore[operator]
                label = (f"imaging {row['imaging']}:" if "imaging" in row
                         else f"σ={row['sigma']:.0f} gain={row['gain']:.1f}:")
                print(f"{preset} {label} h {row.get('h_error_deg', nan):.4f}° "
                      f"line {row.get('line_distance_px', nan):.4f} px "
                      f"u {row.get('u_error_deg', nan):.4f}° spot {row.get('spot_error_px', nan):.3f} px "
                      f"swaps {row.get('identity_swaps')} not measured {row['not_measured']} "
                      f"track {row['track_ms'] or nan:.3f} ms")
    first = next(iter(by_scene.values()))
    print(json.dumps({**first, "scenes": by_scene} if len(by_scene) > 1 else first))


if __name__ == "__main__":
    main()
