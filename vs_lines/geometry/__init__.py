"""Geometry of lines and cameras (numpy only): binormalized Plücker coordinates, motion equations, image lines,
SE(3) helpers and the feature type shared by the simulators and the controller."""

from vs_lines.geometry.camera import in_image, intrinsics, project
from vs_lines.geometry.features import FeatureErrors, LineFeatures, feature_errors
from vs_lines.geometry.image_line import normal_from_pixel_line, normal_from_rho_theta, pixel_line, rho_theta
from vs_lines.geometry.laser import LaserLine, fit_laser_line, laser_beam
from vs_lines.geometry.line import BinormalizedLine, check_rotation, plucker_arrays
from vs_lines.geometry.motion import depth_rate, direction_rate, moment_rate, normal_rate
from vs_lines.geometry.screw import PAPER_FROM_CAMERA, camera_screw, paper_screw
from vs_lines.geometry.se3 import (
    inverse,
    look_at,
    make_pose,
    pose_error,
    se3_exp,
    so3_exp,
    so3_log,
    transform_points,
)

__all__ = [
    "PAPER_FROM_CAMERA",
    "BinormalizedLine",
    "FeatureErrors",
    "LaserLine",
    "LineFeatures",
    "camera_screw",
    "check_rotation",
    "depth_rate",
    "direction_rate",
    "feature_errors",
    "fit_laser_line",
    "in_image",
    "intrinsics",
    "inverse",
    "laser_beam",
    "look_at",
    "make_pose",
    "moment_rate",
    "normal_from_pixel_line",
    "normal_from_rho_theta",
    "normal_rate",
    "paper_screw",
    "pixel_line",
    "plucker_arrays",
    "pose_error",
    "project",
    "rho_theta",
    "se3_exp",
    "so3_exp",
    "so3_log",
    "transform_points",
]
