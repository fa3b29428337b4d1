"""The stated accuracy's coverage study (issue 24): every condition's runs, each taught afresh, the stated
bound against the true error; writes docs/accuracy/coverage.md (stamped with the commit and date) and the raw
records beside it (coverage.jsonl).

    python scripts/accuracy_coverage.py                 # the full study (kinematic 100 runs a condition, cell 6)
    python scripts/accuracy_coverage.py --kinematic 30 --cell 0 --out /tmp/coverage   # a quick look
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from vs_lines.io.provenance import stamp
from vs_lines.io.write import write_text
from vs_lines.studies.coverage import Condition, coverage_table, run_condition

KINEMATIC = (
    Condition("kinematic noise-0.3px", condition="noise-0.3px"),
    Condition("kinematic noise-1px", condition="noise-1px"),
    Condition("kinematic noise-1px, taught 0.7 m", condition="noise-1px", distance_m=0.7),
)
CELL = (
    Condition("cell translation, ideal + shop", "translation", "mujoco", imaging="ideal", scene="shop"),
    Condition("cell complex, ideal + shop", "complex", "mujoco", imaging="ideal", scene="shop"),
    Condition("cell translation, industrial + shop", "translation", "mujoco", imaging="industrial", scene="shop"),
    Condition("cell complex, industrial + shop", "complex", "mujoco", imaging="industrial", scene="shop"),
    Condition("cell translation, harsh + shop", "translation", "mujoco", imaging="harsh", scene="shop"),
    Condition("cell complex, harsh + shop", "complex", "mujoco", imaging="harsh", scene="shop"),
    Condition("cell complex, industrial + shop, taught 0.7 m", "complex", "mujoco", imaging="industrial",
              scene="shop", distance_m=0.7),
)
OUTSIDE = (
    Condition("kinematic focal+5% (outside: calibration)", condition="focal+5%", inside=False),
    Condition("kinematic hand-eye 5°, 2 cm (outside: hand-eye)", condition="hand-eye-5deg-2cm", inside=False),
)
COLUMNS = (("condition", "condition", "{}"), ("runs", "runs", "{}"), ("converged", "converged", "{}"),
           ("covered (t and r)", "covered", "{:.1%}"), ("t ≤ bound", "translation_covered", "{:.1%}"),
           ("r ≤ bound", "rotation_covered", "{:.1%}"),
           ("median t/bound", "median_true_over_bound_translation", "{:.2f}"),
           ("median r/bound", "median_true_over_bound_rotation", "{:.2f}"),
           ("median t [mm]", "median_translation_mm", "{:.3g}"), ("worst t [mm]", "worst_translation_mm", "{:.3g}"),
           ("median r [°]", "median_rotation_deg", "{:.3g}"))


def markdown(rows: list[dict], pooled: dict) -> str:
    """The coverage table."""
    def cell(row: dict, key: str, form: str) -> str:
        value = row.get(key)
        return "—" if value is None else form.format(value)

    lines = ["| " + " | ".join(title for title, _, _ in COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for row in [*rows, pooled]:
        lines.append("| " + " | ".join(cell(row, key, form) for _, key, form in COLUMNS) + " |")
    return "\n".join(lines)


def kept_records(raw: Path) -> dict[str, list[dict]]:
    """The records an earlier (cut-off) study wrote, by condition; a torn last line is dropped."""
    kept: dict[str, list[dict]] = {}
    if raw.exists():
        for line in raw.read_text(encoding="utf-8").splitlines():
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue
            kept.setdefault(record["condition"], []).append(record)
    return kept


def resumed(kept: list[dict], runs: int, seed: int) -> list[dict]:
    """The kept runs of a condition that a study of ``runs`` from ``seed`` can go on from: its first seeds in
    order (each run is taught with its own seed), at most ``runs`` of them; none if they are other seeds."""
    ordered = [r["seed"] for r in kept[:runs]] == list(range(seed, seed + min(len(kept), runs)))
    return kept[:runs] if ordered else []


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kinematic", type=int, default=100, help="runs per kinematic condition")
    parser.add_argument("--cell", type=int, default=6, help="runs per cell condition (0: none)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("docs/accuracy"))
    parser.add_argument("--resume", action="store_true",
                        help="keep the runs coverage.jsonl already holds and run only the rest (a study cut off, "
                             "or one asked for more runs, goes on)")
    args = parser.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    plan = [(c, args.kinematic) for c in (*KINEMATIC, *OUTSIDE)] + [(c, args.cell) for c in CELL if args.cell]
    records: list[dict] = []
    started = time.time()
    args.out.mkdir(parents=True, exist_ok=True)
    raw = args.out / "coverage.jsonl"
    kept = kept_records(raw) if args.resume else {}
    for condition, runs in plan:  # each condition's records kept as soon as it ends
        batch = resumed(kept.get(condition.name, []), runs, args.seed)
        batch += run_condition(condition, runs - len(batch), args.seed + len(batch)) if len(batch) < runs else []
        records += batch
        write_text(raw, "".join(json.dumps(r) + "\n" for r in records))
        print(f"{condition.name}: {runs} runs ({time.time() - started:.0f} s)", file=sys.stderr, flush=True)
    inside = {c.name for c, _ in plan if c.inside}
    rows, pooled = coverage_table(records, inside)
    text = (f"# Stated accuracy: coverage\n\nWritten by `scripts/accuracy_coverage.py --kinematic {args.kinematic} "
            f"--cell {args.cell} --seed {args.seed}` ({stamp()}; {time.time() - started:.0f} s), from the raw "
            "records in `coverage.jsonl` beside this page. Each run is taught afresh (its own seed). *Covered*: the "
            "true translation and rotation errors both within their stated bounds (which hold together at 95 %). "
            "The pooled row counts the conditions inside the bound's claim; the last rows are errors the images "
            "cannot see (the bound names them in `excludes`).\n\n" + markdown(rows, pooled) + "\n")
    write_text(args.out / "coverage.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
