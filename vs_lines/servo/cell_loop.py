"""Settings of the closed loop in the MuJoCo cell (kept apart from the loop, which imports MuJoCo and OpenCV)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from vs_lines.control.activation import ScheduleConfig
from vs_lines.control.gains import Gains


@dataclass(frozen=True)
class CellLoopConfig:
    """What the loop needs besides the cell: gains and schedule, control period [s], budget, tolerances on
    the measured errors (Σ‖u−u*‖, Σ‖h−h*‖, |s−s*| [px]), the render profile, and how long the arm may fail
    to follow (screw scaled below ``min_scale``) before the run stops as unreachable."""

    gains: Gains
    schedule: ScheduleConfig
    dt: float = 0.02
    max_steps: int = 1500
    tol_orientation: float = 2e-4
    tol_image: float = 2e-4
    tol_laser_px: float = 0.05
    profile: Literal["quality", "fast"] = "quality"
    min_scale: float = 0.05
    unreachable_steps: int = 25
    max_orientation_hold: int = 25  #: cycles the edge directions may be predicted (§4.4 singular view)
    lost_cycles: int = 0  #: cycles a lost edge is waited for (arm still, tracker re-detecting) before stopping
