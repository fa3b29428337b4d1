"""The run summary (docs/architecture.md, "The summary JSON") and its atomic writing."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # types only: the summary itself needs nothing but the standard library
    from vs_lines.control.activation import ScheduleConfig
    from vs_lines.control.laws import LawSpec
    from vs_lines.geometry.calibration import CameraCalibration
    from vs_lines.geometry.vectors import Array
    from vs_lines.loop.floor import NoiseFloor, Tolerances


def final_errors(orientation: float, image: float, laser_px: float, translation_m: float, rotation_rad: float,
                 tcp_translation_m: float | None = None) -> dict[str, float | None]:
    """The ``final`` block: measured feature errors and ground-truth pose errors (NaN becomes null); in the
    cell also the torch tip's position error [m] (``tcp_translation_m``)."""
    values = {
        "orientation_error": orientation,
        "image_error": image,
        "laser_error_px": laser_px,
        "translation_error_m": translation_m,
        "rotation_error_deg": math.degrees(rotation_rad),
    }
    if tcp_translation_m is not None:
        values["tcp_translation_error_m"] = tcp_translation_m
    return {key: (float(v) if math.isfinite(v) else None) for key, v in values.items()}


TIMING_KEYS = ("render", "vision", "control", "robot", "physics", "cycle")


def build_summary(scenario: str, sim: str, controller: str, activation: str, seed: int, status: str, steps: int,
                  dt: float, final: dict[str, float | None], timing_ms: dict[str, float], lines_lost: int,
                  **extra: Any) -> dict[str, Any]:
    """The summary of docs/architecture.md, in its key order; stages a simulator does not have time as null,
    ``extra`` keys follow."""
    timing: dict[str, float | None] = dict.fromkeys(TIMING_KEYS)
    timing.update({key: round(value, 4) for key, value in timing_ms.items()})
    return {
        "scenario": scenario, "sim": sim, "controller": controller, "activation": activation, "seed": seed,
        "status": status, "converged": status == "converged", "steps": steps, "sim_time_s": round(steps * dt, 6),
        "final": final, "timing_ms": timing, "lines_lost": lines_lost, **extra,
    }


def stop_rule_summary(law: LawSpec, floor: NoiseFloor, tolerances: Tolerances, schedule: ScheduleConfig
                      ) -> dict[str, Any]:
    """The summary's account of the stop rule: the noise floor measured when teaching, the tolerances and
    latches derived from it, the errors the law drives to zero and what it leaves free."""
    return {
        "noise_floor": floor.as_dict(), "tolerances": tolerances.as_dict(),
        "thresholds": {"translation": schedule.translation_threshold, "depth": schedule.depth_threshold},
        "controls": list(law.controls), "free": law.free,
    }


def laser_summary(k_px_per_m: float, teaching_motion_m: float, feature_filter_s: float) -> dict[str, Any]:
    """The summary's account of the depth sensor as teaching found it: k of eq (51) [px/m], the teaching motion
    along u̲_l [m] and the spot's spread over it (|k| × motion [px]: below 1 px teaching refuses), and the
    features' filter [s] (0: none)."""
    k = abs(float(k_px_per_m)) if math.isfinite(k_px_per_m) else None
    return {"laser": {"k_px_per_m": k, "teaching_motion_m": teaching_motion_m,
                      "teaching_spread_px": None if k is None else k * teaching_motion_m},
            "feature_filter_s": feature_filter_s}


def write_json_atomically(path: Path, data: dict[str, Any]) -> None:
    """Write ``data`` to ``path`` so that a reader never sees half a file (temp file + rename)."""
    path = Path(path)
    descriptor, temporary = tempfile.mkstemp(dir=path.parent or Path("."), prefix=f".{path.name}.", suffix=".tmp")
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)  # mkstemp's 0600 would hide the summary from other users
        with os.fdopen(descriptor, "w", encoding="utf-8") as handle:
            json.dump(data, handle, indent=2)
            handle.write("\n")
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def camera_summary(K: Array, width: int, height: int, calibration_file: str | None = None,
                   calibration: CameraCalibration | None = None) -> dict[str, Any]:
    """The camera a run saw through: its image size [px] and intrinsics (fx, fy, cx, cy) [px], and what the
    vision and the robot were told of it: ``calibration`` null (the simulator's own camera), or the file's path
    with its intrinsics, distortion (k1, k2, p1, p2, k3) and whether it holds the hand-eye mount."""
    block: dict[str, Any] = {"width": int(width), "height": int(height), **_pinhole(K), "calibration": None}
    if calibration is not None:
        block["calibration"] = {"file": calibration_file, **_pinhole(calibration.K),
                                "distortion": [float(c) for c in calibration.distortion],
                                "hand_eye": calibration.T_flange_camera is not None}
    return block


def _pinhole(K: Array) -> dict[str, float]:
    return {"fx": float(K[0, 0]), "fy": float(K[1, 1]), "cx": float(K[0, 2]), "cy": float(K[1, 2])}
