"""Tables and plots of a sweep's results file (``vs-lines sweep --results``): the comparison of the control
laws, per case set (scenario, simulator, condition and start bounds) and, when the file holds several
robustness conditions, per condition. ``vs-lines report`` and ``scripts/compare_laws.py`` both use it.

Markdown needs numpy only; the plot imports matplotlib when it is drawn (``pip install "vs-lines[figures]"``).
"""

from __future__ import annotations

import io
import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vs_lines.control.laws import LAWS
from vs_lines.errors import VsLinesError
from vs_lines.io import read_text, write_bytes
from vs_lines.plants import KINEMATIC

Record = dict[str, Any]
REQUIRED = ("controller", "converged", "status")  #: keys every results line carries
HEADER = ("| controller | converged | median steps | median sim time [s] | median final error [m] | "
          "median junction excursion [px] | lost view | median path [m] | median closest plane [m] |")
GROUP_KEYS = ("scenario", "sim", "condition", "max_translation_m", "min_rotation_deg", "max_rotation_deg")


def read_records(path: Path) -> list[Record]:
    """Every record of a results file, strictly: unlike a resuming sweep, a report never skips a line.

    Raises:
        VsLinesError: a missing or empty file, or a line that is not a JSON record with the results keys,
            naming the file and the line.
    """
    path = Path(path)
    text = read_text(path, VsLinesError, f"no such results file (write one with `vs-lines sweep --results {path}`)",
                     "cannot be read as a results file")
    records = [_parse(path, number, line) for number, line in enumerate(text.splitlines(), start=1) if line.strip()]
    if not records:
        raise VsLinesError(f"{path}: holds no results (an empty file: did the sweep run?)")
    return records


def _parse(path: Path, number: int, line: str) -> Record:
    try:
        record = json.loads(line)
    except json.JSONDecodeError as error:
        raise VsLinesError(f"{path}:{number}: not a JSON line ({error.msg}, column {error.colno})") from None
    except RecursionError:
        raise VsLinesError(f"{path}:{number}: not a sweep record: nested too deeply") from None
    if not isinstance(record, dict):
        raise VsLinesError(f"{path}:{number}: expected a JSON object, got {type(record).__name__}")
    missing = [key for key in REQUIRED if key not in record]
    if missing:
        raise VsLinesError(f"{path}:{number}: not a sweep record: lacks {', '.join(missing)}")
    return record


def controllers_of(records: Sequence[Record]) -> tuple[str, ...]:
    """The controllers in the records: the built-in laws in their registry order, then any other."""
    seen = list(dict.fromkeys(r["controller"] for r in records))
    return tuple([name for name in LAWS if name in seen] + [name for name in seen if name not in LAWS])


def case_sets(records: Sequence[Record]) -> dict[str, list[Record]]:
    """The records grouped by scenario, simulator, condition and start bounds, under a readable title."""
    groups: dict[str, list[Record]] = {}
    for record in records:
        groups.setdefault(_title(record), []).append(record)
    return groups


def _title(record: Record) -> str:
    parts = [f"`{record.get('scenario', '?')}`", str(record.get("sim", KINEMATIC)),
             str(record.get("condition", "nominal"))]
    if "max_translation_m" in record:
        parts.append(f"translation ≤ {record['max_translation_m']} m")
    if record.get("min_rotation_deg"):
        parts.append(f"rotation {record['min_rotation_deg']}–{record.get('max_rotation_deg', 180)}°")
    elif "max_rotation_deg" in record:
        parts.append(f"rotation ≤ {record['max_rotation_deg']}°")
    return ", ".join(parts)


def _median(records: Sequence[Record], key: str, scale: float = 1.0) -> float | None:
    values = [r[key] for r in records if r.get(key) is not None]
    return float(np.median(values)) * scale if values else None


def _text(value: float | None, spec: str = ".3g") -> str:
    return "–" if value is None else format(value, spec)


def controller_table(records: Sequence[Record], controllers: Sequence[str] | None = None) -> list[str]:
    """Markdown rows, one per controller: converged fraction; steps and sim time of the converged runs; final
    error, junction excursion, lost-view count, path length and closest plane over all runs ("–": none)."""
    rows = [HEADER, "|" + "---|" * 9]
    for controller in controllers or controllers_of(records):
        mine = [r for r in records if r["controller"] == controller]
        done = [r for r in mine if r["converged"]]
        lost = sum(r["status"] == "lost_features" for r in mine)
        cells = [_median(done, "steps"), _median(done, "sim_time_s"), _median(mine, "translation_error_m"),
                 _median(mine, "max_junction_offset_px")]
        rows.append(f"| {controller} | {len(done)}/{len(mine)} ({100 * len(done) / max(len(mine), 1):.1f} %) | "
                    + " | ".join(map(_text, cells)) + f" | {lost} | {_text(_median(mine, 'path_length_m'))} | "
                    f"{_text(_median(mine, 'min_plane_distance_m'))} |")
    return rows


def condition_cell(records: Sequence[Record]) -> str:
    """Converged fraction and median final error in mm / °, as ``100 %, 1.2e-05 / 1.3e-13``."""
    if not records:
        return "–"
    done = np.mean([r["converged"] for r in records])
    mm, deg = _median(records, "translation_error_m", 1e3), _median(records, "rotation_error_deg")
    return f"{100 * done:.0f} %, {_text(mm, '.2g')} / {_text(deg, '.2g')}"


def conditions_table(records: Sequence[Record], controllers: Sequence[str] | None = None) -> list[str]:
    """Markdown rows, one per robustness condition, a cell per controller (:func:`condition_cell`)."""
    controllers = tuple(controllers or controllers_of(records))
    rows = ["| condition | " + " | ".join(controllers) + " |", "|---|" + "---|" * len(controllers)]
    for condition in dict.fromkeys(r.get("condition", "nominal") for r in records):
        mine = [r for r in records if r.get("condition", "nominal") == condition]
        rows.append(f"| {condition} | " + " | ".join(
            condition_cell([r for r in mine if r["controller"] == c]) for c in controllers) + " |")
    return rows


def markdown_report(records: Sequence[Record], source: str = "") -> str:
    """The whole report: a table per case set, then the conditions table when there are several conditions."""
    controllers = controllers_of(records)
    lines = [f"# Control laws compared{f' ({source})' if source else ''}", ""]
    for title, group in case_sets(records).items():
        lines += [f"## {title} ({len(group)} runs)", "", *controller_table(group, controllers), ""]
    if len({r.get("condition", "nominal") for r in records}) > 1:
        lines += ["## Robustness conditions (converged fraction, median final error mm / °)", "",
                  *conditions_table(records, controllers), ""]
    return "\n".join(lines)


def plot_comparison(groups: dict[str, list[Record]], path: Path, controllers: Sequence[str] | None = None) -> Path:
    """Converged fraction per controller and case set (bars) and, where the records have it, the camera path
    length of the converged runs of the first set (box plot); saved as a PNG at ``path``.

    Raises:
        VsLinesError: matplotlib is not installed.
    """
    plt = _pyplot()
    records = [r for group in groups.values() for r in group]
    controllers = tuple(controllers or controllers_of(records))
    first = next(iter(groups.values()))
    has_paths = any("path_length_m" in r for r in first)
    fig, axes = plt.subplots(1, 2 if has_paths else 1, figsize=(11 if has_paths else 6, 4.2), squeeze=False,
                             constrained_layout=True)
    _converged_bars(axes[0, 0], groups, controllers)
    if has_paths:
        _path_boxes(axes[0, 1], first, controllers, legend_labels(list(groups))[0])
    image = io.BytesIO()
    fig.savefig(image, format="png", dpi=110)
    plt.close(fig)
    write_bytes(path, image.getvalue())  # atomic: a full disk leaves the previous figure, or none
    return path


def _converged_bars(axis: Any, groups: dict[str, list[Record]], controllers: Sequence[str]) -> None:
    width = 0.8 / len(groups)
    positions = np.arange(len(controllers))
    for k, (label, records) in enumerate(zip(legend_labels(list(groups)), groups.values(), strict=True)):
        fractions = [np.mean([r["converged"] for r in records if r["controller"] == c] or [np.nan])
                     for c in controllers]
        axis.bar(positions + k * width, fractions, width, label=label)
    axis.set(xticks=positions + width * (len(groups) - 1) / 2, xticklabels=controllers, ylim=(0, 1.05),
             ylabel="converged fraction", title="converged (each law's stop rule)")
    axis.tick_params(axis="x", labelrotation=25)  # six law names side by side overlap otherwise
    axis.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=min(len(groups), 3))


def legend_labels(titles: Sequence[str]) -> list[str]:
    """The parts of the case-set titles that tell them apart (all of a title when there is one)."""
    split = [title.replace("`", "").split(", ") for title in titles]
    shared = set.intersection(*map(set, split)) if len(split) > 1 else set()
    return [", ".join(part for part in parts if part not in shared) or ", ".join(parts) for parts in split]


def _path_boxes(axis: Any, records: Sequence[Record], controllers: Sequence[str], label: str) -> None:
    lengths = [[r["path_length_m"] for r in records if r["controller"] == c and r["converged"]] or [np.nan]
               for c in controllers]
    axis.boxplot(lengths)
    axis.set(xticks=np.arange(1, len(controllers) + 1), xticklabels=controllers, ylabel="[m]",
             title=f"camera path length of the converged runs ({label})")
    axis.tick_params(axis="x", labelrotation=25)


def _pyplot() -> Any:
    """matplotlib.pyplot on the file-only Agg backend, or a clear error."""
    try:
        import matplotlib
    except ImportError:
        raise VsLinesError('plots need matplotlib: pip install "vs-lines[figures]" (or leave out --out for the '
                           "tables only)") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_report(results: Path, out: Path | None, echo: Callable[[str], None]) -> list[Path]:
    """Print the markdown report of ``results`` with ``echo``; with ``out``, also draw ``out/comparison.png``.
    Returns the files written."""
    records = read_records(results)
    echo(markdown_report(records, str(results)))
    if out is None:
        return []
    out.mkdir(parents=True, exist_ok=True)
    return [plot_comparison(case_sets(records), out / "comparison.png")]
