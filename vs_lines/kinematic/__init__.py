"""The ideal-camera plant (for tests, theorem checks and Monte-Carlo sweeps): exact features of known 3D
lines, an ideal laser, exact SE(3) integration, batched over runs. The loop that drives it is
:mod:`vs_lines.loop.loop`; :func:`vs_lines.plants.kinematic_run.simulate` runs it."""

from vs_lines.kinematic.observe import Observation, observe
from vs_lines.kinematic.plant import KinematicPlant
from vs_lines.kinematic.sensors import IdealCamera, LaserPointer
from vs_lines.kinematic.teach import Teaching, teach
from vs_lines.model.part import LineSet, orthogonal_trihedron

__all__ = [
    "IdealCamera",
    "KinematicPlant",
    "LaserPointer",
    "LineSet",
    "Observation",
    "Teaching",
    "observe",
    "orthogonal_trihedron",
    "teach",
]
