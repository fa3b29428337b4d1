"""The plants: what the loop servoes (a sensor, an actuator or none, ground truth where one exists).

This package's front is the plant registry (:mod:`vs_lines.plants.registry`), the one place a plant's name is
compared; it imports no heavy package (MuJoCo, Pinocchio, OpenCV, rerun)."""

from vs_lines.plants.registry import (
    COMMANDS,
    DEFAULTS,
    KINEMATIC,
    MUJOCO,
    PLANTS,
    REPLAY,
    PlantEntry,
    check_serves,
    choices,
    default,
    names,
    plant,
    plants_help,
)

__all__ = ["COMMANDS", "DEFAULTS", "KINEMATIC", "MUJOCO", "PLANTS", "REPLAY", "PlantEntry", "check_serves",
           "choices", "default", "names", "plant", "plants_help"]
