"""A scenario built in code instead of a TOML file, run in the ideal-camera simulator (or, with ``--cell``,
briefly in the MuJoCo cell from rendered images).

The dictionary has the sections and keys of a scenario file (README, *Scenarios*) and is validated the same
way: every mistake is reported at once, naming the key. Here the taught pose looks at the junction from 45 cm,
and the camera starts 8 cm off and turned by 25° about a tilted axis.

    python examples/scenario_in_code.py [--rotation-deg 25] [--cell --max-steps 100]
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from vs_lines.config.scenario import Scenario, scenario_from_dict
from vs_lines.loop.run import run_in_cell, run_scenario


def tilted_start(rotation_deg: float) -> Scenario:
    """The scenario: taught 45 cm from the junction, started 8 cm off and turned by ``rotation_deg``."""
    axis = np.array([0.3, -0.5, 1.0]) / np.linalg.norm([0.3, -0.5, 1.0])
    return scenario_from_dict({
        "name": "tilted-start",
        "description": "built in examples/scenario_in_code.py",
        "desired": {"distance": 0.45, "view_direction": [-1.0, -1.0, -1.0], "up": [0.0, 0.0, 1.0]},
        "initial": {"translation": [0.06, -0.04, 0.03],
                    "rotation_vector": (math.radians(rotation_deg) * axis).tolist()},
        "control": {"mu_u": 0.8, "mu_h": 1.0, "activation": "simultaneous"},
        "run": {"max_steps": 4000},
    })


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rotation-deg", type=float, default=25.0, help="initial rotation [deg]")
    parser.add_argument("--cell", action="store_true", help="run in the MuJoCo cell instead (slower)")
    parser.add_argument("--max-steps", type=int, default=None, help="step budget (default: the scenario's)")
    args = parser.parse_args()
    scenario = tilted_start(args.rotation_deg)
    if args.cell:
        summary = run_in_cell(scenario, max_steps=args.max_steps, render="fast")
    else:
        summary = run_scenario(scenario, max_steps=args.max_steps).summary
    final = summary["final"]
    print(f"{scenario.name}: {summary['status']} after {summary['steps']} cycles ({summary['sim']}); final "
          f"{1e3 * final['translation_error_m']:.3g} mm, {final['rotation_error_deg']:.3g}°")
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
