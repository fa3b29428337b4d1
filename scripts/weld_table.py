"""The weld table of the README from `vs-lines weld` summaries: one row per seam of each summary, labelled by
the run (``LABEL=PATH.json`` arguments), with the issue's bounds checked (RMS ≤ 0.3 mm and max ≤ 0.5 mm of
lateral and standoff error, speed within 5 %).

    python scripts/weld_table.py "visual, nominal part=nominal.json" "CAD, misplaced=cad.json"
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

BOUNDS = {"rms_lateral_mm": 0.3, "rms_standoff_mm": 0.3, "max_lateral_mm": 0.5, "max_standoff_mm": 0.5}
COLUMNS = ("length_m", "rms_lateral_mm", "max_lateral_mm", "rms_standoff_mm", "max_standoff_mm", "speed_error_pct",
           "angle_error_deg")


def within(seam: dict) -> bool:
    """The seam was welded within the bounds."""
    return (seam.get("status") == "welded" and all(seam[key] <= bound for key, bound in BOUNDS.items())
            and abs(seam["speed_error_pct"]) <= 5.0)


def rows(label: str, summary: dict) -> list[str]:
    """The table rows of one summary."""
    weld = summary.get("weld", {})
    metres, degrees = weld.get("part_offset_m_deg", [0.0, 0.0])
    conditions = f"{metres * 100:g} cm, {degrees:g}°, sag {weld.get('seam_sag_mm', 0):g} mm"
    out = []
    for seam in summary["seams"]:
        values = " | ".join(f"{seam[c] + 0.0:.3g}" if c in seam else "–" for c in COLUMNS)  # + 0.0: no "-0"
        out.append(f"| {label} | {conditions} | {seam['seam']} | {seam['status']} | {values} | "
                   f"{'yes' if within(seam) else 'no'} |")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", metavar="LABEL=PATH.json")
    args = parser.parse_args()
    print("| run | part | seam | status | welded [m] | RMS lateral [mm] | max lateral [mm] | RMS standoff [mm] | "
          "max standoff [mm] | speed error [%] | RMS angle error [°] | within bounds |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for run in args.runs:
        label, path = run.rsplit("=", 1)
        for row in rows(label, json.loads(Path(path).read_text())):
            print(row)


if __name__ == "__main__":
    main()
