"""Choose κ₀ and θ₀ of ``plucker-visible`` (the gated centring weight κ(L_u) = κ₀ √(L_u / (L_u + L₀)),
``vs_lines/control/rotation.py``) by a recorded study; writes ``docs/comparison/visibility-law.md``.

Tuning: every (κ₀, θ₀) of the grid on the seeded hard set of ``vs-lines sweep --min-rotation-deg 60
--max-rotation-deg 170`` (``complex``'s taught pose, kinematic, the paper's gains of ``complex``), with the
640×480 borders and without (``--unbounded``), seed ``--tune-seed``. The choice (:func:`choose`), among the
gated laws: the largest converged fraction in the worse of the two border settings, then the smaller κ₀, then
the fewest median steps with borders. θ₀ = 0 is the previous, ungated law (constant κ₀), kept as the
reference.

Held out: the choice and the previous law (κ₀ = 8, θ₀ = 0) on seed ``--seed`` (the CLI's default 0), hard set
both ways and the nominal set (rotation ≤ 60°) with borders; and each one's closed loop linearised at the
taught pose with ``time_constant = 1`` (``vs_lines/loop/linearisation.py``). The starts are the CLI sweep's
(``initial_offset``), so ``vs-lines sweep`` with the same seed and options gives the same figures.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Iterable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from vs_lines.config.scenario import load_scenario, scenario_from_dict
from vs_lines.control.laws import LawSpec, visible_law
from vs_lines.control.rotation import CENTRING_GATE_DEG, CENTRING_WEIGHT
from vs_lines.io.provenance import stamp
from vs_lines.loop.linearisation import linearise
from vs_lines.loop.setups import kinematic_setup
from vs_lines.plants.kinematic_run import simulate
from vs_lines.studies.sweep import SweepSpec, initial_offset

KAPPAS = (2.0, 4.0, 8.0, 16.0)
GATES_DEG = (0.0, 10.0, 20.0, 40.0)
PREVIOUS = (8.0, 0.0)  #: the law before the gate: κ = 8 everywhere
CHUNK = 50  #: runs simulated together, as the CLI sweep does


class Outcome(NamedTuple):
    """Converged runs of a set and the median steps of those that converged."""

    converged: int
    runs: int
    median_steps: float

    def cell(self) -> str:
        return f"{self.converged}/{self.runs} ({100 * self.converged / self.runs:.1f} %), {self.median_steps:.0f}"


def law(kappa: float, gate_deg: float) -> LawSpec:
    return LawSpec(f"plucker-visible κ₀={kappa:g} θ₀={gate_deg:g}°", visible_law(kappa, gate_deg))


def chunks(runs: int) -> Iterable[list[int]]:
    for start in range(0, runs, CHUNK):
        yield list(range(start, min(start + CHUNK, runs)))


def outcome(spec: SweepSpec, kappa: float, gate_deg: float) -> Outcome:
    """Run ``spec``'s starts with (κ₀, θ₀), chunk by chunk as the CLI sweep does."""
    setup = dataclasses.replace(spec.setup("plucker"), controller=law(kappa, gate_deg))
    desired = spec.scenario.desired_pose()
    status, steps = [], []
    for runs in chunks(spec.runs):
        offsets = np.stack([initial_offset(spec, setup, desired, run)[0] for run in runs])
        result = simulate(setup, desired, desired @ offsets, keep_history=False)
        status.append(result.status == "converged")
        steps.append(result.steps)
    ok, n = np.concatenate(status), np.concatenate(steps)
    return Outcome(int(ok.sum()), len(ok), float(np.median(n[ok])) if ok.any() else float("nan"))


def hard_set(seed: int, runs: int, unbounded: bool, min_deg: float = 60.0, max_deg: float = 170.0) -> SweepSpec:
    return SweepSpec(load_scenario("complex"), runs=runs, seed=seed, unbounded=unbounded,
                     min_rotation_deg=min_deg, max_rotation_deg=max_deg)


def rates(kappa: float, gate_deg: float) -> tuple[str, str]:
    """The linearisation's −eig [1/s] and ‖∂ω/∂t‖/‖∂ω/∂θ‖ at ``complex``'s taught pose, time_constant = 1."""
    scenario = scenario_from_dict({
        "desired": load_scenario("complex").values["desired"],
        "initial": {"translation": [0.0, 0.0, 0.0], "rotation_vector": [0.0, 0.0, 0.0]},
        "control": {"time_constant": 1.0, "activation": "simultaneous"}})
    lin = linearise(kinematic_setup(scenario, controller=law(kappa, gate_deg)), scenario.desired_pose())
    return ", ".join(f"{r:.3g}" for r in np.real(lin.rates)), f"{lin.coupling:.2g}"


def choose(table: dict[tuple[float, float], tuple[Outcome, Outcome]]) -> tuple[float, float]:
    """Among the gated laws (θ₀ > 0; θ₀ = 0 fails the linearisation at the goal): most converged in the worse
    border setting, then the smaller κ₀ (the fastest rotation mode far from the goal is μ_u (2 + κ₀), and a few
    steps of median are within the sets' spread), then the fewest median steps with borders."""
    def key(item: tuple[tuple[float, float], tuple[Outcome, Outcome]]) -> tuple[float, float, float]:
        (kappa, _), (bordered, unbounded) = item
        worst = min(bordered.converged / bordered.runs, unbounded.converged / unbounded.runs)
        return (-worst, kappa, bordered.median_steps)
    return min(((k, v) for k, v in table.items() if k[1] > 0), key=key)[0]


def tuning_lines(table: dict[tuple[float, float], tuple[Outcome, Outcome]], chosen: tuple[float, float]) -> list[str]:
    lines = ["| κ₀ | θ₀ | 640×480 borders: converged, median steps | no borders: converged, median steps |",
             "|---|---|---|---|"]
    for (kappa, gate), (bordered, unbounded) in table.items():
        mark = " **(chosen)**" if (kappa, gate) == chosen else " (previous law)" if (kappa, gate) == PREVIOUS else ""
        lines.append(f"| {kappa:g} | {gate:g}°{mark} | {bordered.cell()} | {unbounded.cell()} |")
    return lines


def held_out_lines(seed: int, runs: int, chosen: tuple[float, float]) -> list[str]:
    lines = ["| law | hard set, 640×480 borders | hard set, no borders | nominal set (≤ 60°), borders | "
             "−eig at the goal, τ = 1 s [1/s] | ‖∂ω/∂t‖ / ‖∂ω/∂θ‖ |", "|---|---|---|---|---|---|"]
    for name, (kappa, gate) in (("previous (κ = 8, ungated)", PREVIOUS), (f"chosen (κ₀ = {chosen[0]:g}, θ₀ = "
                                                                          f"{chosen[1]:g}°)", chosen)):
        cells = [outcome(hard_set(seed, runs, False), kappa, gate), outcome(hard_set(seed, runs, True), kappa, gate),
                 outcome(hard_set(seed, runs, False, 0.0, 60.0), kappa, gate)]
        eig, coupling = rates(kappa, gate)
        lines.append(f"| {name} | " + " | ".join(c.cell() for c in cells) + f" | {eig} | {coupling} |")
        print(lines[-1], flush=True)
    return lines


def main() -> None:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tune-runs", type=int, default=300, help="hard starts per grid point (default: %(default)s)")
    parser.add_argument("--tune-seed", type=int, default=1)
    parser.add_argument("--runs", type=int, default=500, help="held-out starts per set (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0, help="held-out seed (default: %(default)s)")
    parser.add_argument("--out", type=Path, default=Path("docs/comparison/visibility-law.md"))
    args = parser.parse_args()
    stamped = stamp()  # the code the figures come from: taken before the runs
    table = {}
    for kappa in KAPPAS:
        for gate in GATES_DEG:
            table[kappa, gate] = (outcome(hard_set(args.tune_seed, args.tune_runs, False), kappa, gate),
                                  outcome(hard_set(args.tune_seed, args.tune_runs, True), kappa, gate))
            print(f"κ₀ = {kappa:g}, θ₀ = {gate:g}°: " + "; ".join(o.cell() for o in table[kappa, gate]), flush=True)
    chosen = choose(table)
    rule = " ".join((choose.__doc__ or "").split())
    defaults = (CENTRING_WEIGHT, CENTRING_GATE_DEG)
    agree = ("the defaults in `vs_lines/control/rotation.py` are this choice" if defaults == chosen else
             f"**the defaults in `vs_lines/control/rotation.py` (κ₀ = {defaults[0]:g}, θ₀ = {defaults[1]:g}°) are "
             "not this choice**")
    text = [
        "# plucker-visible: the centring weight chosen by a study", "",
        f"Written by `python scripts/visibility_study.py` ({stamped}). Kinematic, `complex`'s taught pose and "
        "gains; starts as `vs-lines sweep` draws them; converged runs of the set, and the median steps (20 ms "
        "each) of those that converged.", "",
        f"## Tuning: seed {args.tune_seed}, {args.tune_runs} hard starts (rotation 60–170°, translation ≤ 0.3 m)",
        "", *tuning_lines(table, chosen), "",
        f"Chosen: κ₀ = {chosen[0]:g}, θ₀ = {chosen[1]:g}° ({rule}); {agree}.", "",
        f"## Held out: seed {args.seed}, {args.runs} starts per set", "",
        *held_out_lines(args.seed, args.runs, chosen), "",
        "The linearisation is the real loop's (features → law → screw) by central finite differences "
        "(`vs_lines/loop/linearisation.py`), with `time_constant = 1` instead of `complex`'s gains.", ""]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(text), encoding="utf-8")
    print("\n".join(text))


if __name__ == "__main__":
    main()
