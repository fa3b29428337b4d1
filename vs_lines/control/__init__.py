"""The paper's control laws as pure functions (geometry only): rotation (33, 43), translation (34-35, 39, 45,
47, 49), depth from the laser (51-53), activation schedules (40, §3.2, §4.5) and the complete law."""

from vs_lines.control.activation import (
    Activation,
    ScheduleConfig,
    ScheduleState,
    activation_weights,
    initial_schedule,
    smoothstep,
    update_schedule,
)
from vs_lines.control.depth import depth_control, ideal_depth_control, identify_depth_gain
from vs_lines.control.gains import Gains
from vs_lines.control.law import PluckerCommand, plucker_law
from vs_lines.control.rotation import orientation_error, rotation_control
from vs_lines.control.translation import (
    alignment_error,
    depth_weighted_translation_control,
    image_error_vector,
    trihedron_translation_control,
    unprojected_translation_control,
    weighted_translation_control,
)

__all__ = [
    "Activation", "Gains", "PluckerCommand", "ScheduleConfig", "ScheduleState", "activation_weights",
    "alignment_error", "depth_control", "depth_weighted_translation_control", "ideal_depth_control",
    "identify_depth_gain", "image_error_vector", "initial_schedule", "orientation_error", "plucker_law",
    "rotation_control", "smoothstep", "trihedron_translation_control", "unprojected_translation_control",
    "update_schedule", "weighted_translation_control",
]
