"""The ideal-camera simulator (for tests, theorem checks and Monte-Carlo sweeps): exact features of known 3D
lines, an ideal laser, exact SE(3) integration, batched over runs."""

from vs_lines.kinematic.observe import Observation, observe
from vs_lines.kinematic.part import LineSet, orthogonal_trihedron
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.kinematic.simulator import (
    STATUSES,
    History,
    KinematicSetup,
    SimulationResult,
    Tolerances,
    simulate,
)
from vs_lines.kinematic.teach import Teaching, teach

__all__ = [
    "STATUSES",
    "History",
    "IdealCamera",
    "KinematicSetup",
    "LaserPointer",
    "LineSet",
    "Observation",
    "SimulationResult",
    "Teaching",
    "Tolerances",
    "observe",
    "orthogonal_trihedron",
    "simulate",
    "teach",
]
