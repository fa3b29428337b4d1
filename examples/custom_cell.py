"""A cell of your own, built in code: another arm, a calibrated camera and the part where your cell has it;
taught and servoed in the MuJoCo cell from rendered images, and the result read back.

The cell is described by the same sections as a scenario file ([robot], [camera], [part]; README,
*Scenarios*), validated the same way. Here a UR10 (or ``--robot panda``, ``ur3``, ``ur5``, a URDF path) looks
with a camera of non-square pixels and an off-centre principal point at the trihedron moved 5 cm along the
floor, and is taught 10 cm sideways from where it starts (the `translation` scenario).

    python examples/custom_cell.py [--robot ur10] [--max-steps 600]
"""

from __future__ import annotations

import argparse
import json
import math

from vs_lines.config.scenario import Scenario, scenario_from_dict
from vs_lines.loop.run import run_in_cell
from vs_lines.loop.run_cell import teach_and_servo
from vs_lines.loop.setups import cell_loop


def my_cell(robot: str) -> Scenario:
    """The `translation` task in a cell with ``robot``, a calibrated 640×480 camera and the part moved."""
    return scenario_from_dict({
        "name": f"my-cell-{robot}",
        "description": "built in examples/custom_cell.py",
        "desired": {"distance": 0.5, "view_direction": [-1, -1, -1], "up": [0, 0, 1]},
        "initial": {"translation": [0.1, 0.0, 0.0], "rotation_vector": [0.0, 0.0, 0.0]},
        "control": {"mu_u": 0.8, "mu_h": 1.0, "mu_l": 1.0, "activation": "simultaneous"},
        "robot": {"model": robot},                                    # base placed from the arm's reach
        "camera": {"fx": 560.0, "fy": 548.0, "cx": 334.5, "cy": 229.5},  # [px] fx ≠ fy, 15 px off centre
        "part": {"position": [0.95, 0.55, 0.10], "rotation_vector": [0.0, 0.0, 3.14159]},
        "cell": {"render": "fast"},
    })


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="ur10", help="ur3, ur5, ur10, panda or a URDF path")
    parser.add_argument("--max-steps", type=int, default=None, help="step budget (default: the scenario's)")
    parser.add_argument("--summary-only", action="store_true", help="run_in_cell: just the summary JSON")
    args = parser.parse_args()
    scenario = my_cell(args.robot)
    if args.summary_only:
        print(json.dumps(run_in_cell(scenario, max_steps=args.max_steps)))
        return
    run = teach_and_servo(scenario, cell_loop(scenario, max_steps=args.max_steps))  # build, teach, servo
    result, config = run.result, run.config
    print(f"{config.rig.name} ({len(config.rig.joints)} joints) standing at {config.rig.T_world_base[:3, 3].round(3)}"
          f" m: {result.status} after {result.steps} cycles; final {1e3 * result.translation_error_m:.3g} mm, "
          f"{math.degrees(result.rotation_error_rad):.3g}°; noise floor {run.teaching.floor.orientation:.2g}")
    print(json.dumps({"robot": config.rig.name, "status": result.status, "steps": result.steps,
                      "translation_error_m": result.translation_error_m,
                      "rotation_error_deg": math.degrees(result.rotation_error_rad)}))


if __name__ == "__main__":
    main()
