"""The run summary (ARCHITECTURE.md, "The summary JSON") and its atomic writing."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any


def final_errors(orientation: float, image: float, laser_px: float, translation_m: float, rotation_rad: float
                 ) -> dict[str, float | None]:
    """The ``final`` block: measured feature errors and ground-truth pose errors (NaN becomes null)."""
    values = {
        "orientation_error": orientation,
        "image_error": image,
        "laser_error_px": laser_px,
        "translation_error_m": translation_m,
        "rotation_error_deg": math.degrees(rotation_rad),
    }
    return {key: (float(v) if math.isfinite(v) else None) for key, v in values.items()}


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
