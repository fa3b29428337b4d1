"""A batch study: a seeded kinematic sweep of two laws, read back into a table and plotted.

How many cycles does each law need to converge, against the initial rotation? The sweep appends one JSON line
per run to ``--results`` (a rerun resumes, as ``vs-lines sweep`` does); the records are read back into
columns (one numpy array per key), tabulated per law, and plotted as steps against the initial rotation.
The plot needs matplotlib (``pip install "vs-lines[figures]"``); without it the example says so and still
prints the table.

    python examples/batch_study.py [--runs 40] [--results study.jsonl] [--out study.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from vs_lines.config.scenario import load_scenario
from vs_lines.studies.report import controller_table, read_records
from vs_lines.studies.sweep import SweepSpec, sweep

LAWS = ("plucker", "point-ibvs")


def columns(records: list[dict]) -> dict[str, np.ndarray]:
    """The records as a table: one array per key, a row per run (NaN where a run lacks the key)."""
    keys = dict.fromkeys(key for record in records for key in record)
    return {key: np.array([record.get(key, np.nan) for record in records]) for key in keys}


def plot(table: dict[str, np.ndarray], path: Path) -> bool:
    """Steps to converge against the initial rotation, a colour per law; False (and a message) without
    matplotlib."""
    try:
        import matplotlib
    except ImportError:
        print('batch_study: matplotlib is not installed, so no plot: pip install "vs-lines[figures]"',
              file=sys.stderr)
        return False
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axis = plt.subplots(figsize=(6, 4), constrained_layout=True)
    for law in LAWS:
        mine = (table["controller"] == law) & table["converged"].astype(bool)
        axis.scatter(table["initial_rotation_deg"][mine], table["steps"][mine], label=law, s=18)
    axis.set(xlabel="initial rotation [deg]", ylabel="cycles to converge", title="kinematic sweep, scenario complex")
    axis.legend()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=40, help="runs per law (default: %(default)s)")
    parser.add_argument("--results", type=Path, default=Path("study.jsonl"), help="results file (JSON lines)")
    parser.add_argument("--out", type=Path, default=Path("study.png"), help="the plot (PNG)")
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: one per CPU)")
    args = parser.parse_args()
    spec = SweepSpec(load_scenario("complex"), LAWS, args.runs, seed=1, max_translation_m=0.2, max_rotation_deg=90)
    summary = sweep(spec, args.results, args.workers)
    records = read_records(args.results)
    table = columns(records)
    print("\n".join(controller_table(records, LAWS)))
    for law in LAWS:
        done = (table["controller"] == law) & table["converged"].astype(bool)
        print(f"{law}: {done.sum()}/{(table['controller'] == law).sum()} converged, median "
              f"{np.median(table['steps'][done]) if done.any() else float('nan'):.0f} cycles")
    print(f"{summary['runs_per_s']} runs/s")
    if plot(table, args.out):
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
