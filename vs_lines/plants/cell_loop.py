"""Settings of the closed loop in the MuJoCo cell (kept apart from the loop, which imports MuJoCo and OpenCV)."""

from __future__ import annotations

from dataclasses import dataclass, field

from vs_lines import settings
from vs_lines.control.activation import ScheduleConfig
from vs_lines.control.gains import Gains
from vs_lines.control.laws import BaselineConfig, LawSpec
from vs_lines.geometry.calibration import CameraCalibration
from vs_lines.loop.accuracy import Requirement
from vs_lines.loop.floor import StopOverrides
from vs_lines.model.imaging import Imaging


@dataclass(frozen=True)
class CellLoopConfig:
    """What the loop needs besides the cell: the law and its gains, the schedule, control period [s], budget,
    the stop rule's overrides (None: from the measured noise floor), the render profile and imaging, and how
    long the arm may fail to follow (screw scaled below ``min_scale``) before the run stops as unreachable."""

    gains: Gains
    schedule: ScheduleConfig
    controller: str | LawSpec = "plucker"
    baseline: BaselineConfig = field(default_factory=BaselineConfig)
    dt: float = 0.02
    max_steps: int = 1500
    overrides: StopOverrides = field(default_factory=StopOverrides)
    settle_steps: int = 10
    profile: settings.Profile = settings.RENDER.default
    render_ahead: bool = settings.RENDER_AHEAD.default  #: render each frame while the last is measured
    imaging: Imaging = field(default_factory=Imaging)
    min_scale: float = 0.05
    unreachable_steps: int = 25
    max_orientation_hold: int = 25  #: cycles the edge directions may be predicted (§4.4 singular view)
    lost_cycles: int = 0  #: cycles a lost edge is waited for (arm still, tracker re-detecting) before stopping
    feature_filter: float = 0.0  #: time constant of the features' exponential filter [s] (0: none)
    #: what the vision and the robot are told about the camera (K, distortion, mount); None: the cell's truth
    calibration: CameraCalibration | None = None
    requirement: Requirement = Requirement()  #: the accuracy a run must state to end converged
