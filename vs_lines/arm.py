"""The arm's description, a plain value shared by the MuJoCo cell and the Pinocchio model: the UR5 URDF, its
joint names and flange frame, its reach, its base pose and the camera mount.

Frames (all 4×4 homogeneous matrices, ``T_ab`` maps coordinates in b to a, X_a = R_ab X_b + t_ab, metres):

==================  ==========================================================================================
``world``           the cell frame, z up, floor at z = 0
``base``            the URDF root link ``base_link`` of the UR5
``flange``          the URDF frame ``tool0`` (z out of the flange)
``camera``          the eye-in-hand camera, computer-vision axes: x right, y down, z forward (optical axis)
==================  ==========================================================================================

Numpy only: both :mod:`vs_lines.cell` (MuJoCo) and :mod:`vs_lines.robot` (Pinocchio) build from this, so
neither imports the other (docs/architecture.md); they meet in :mod:`vs_lines.servo`.
"""

from __future__ import annotations

import importlib.metadata
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vs_lines.errors import RobotError
from vs_lines.geometry.line import check_rotation
from vs_lines.geometry.vectors import Array

#: The six actuated joints of the UR5, base to wrist, in the order of q and q̇.
UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
              "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
#: The URDF frame the camera is mounted on.
FLANGE_FRAME = "tool0"
#: Distance from the shoulder-lift axis to the flange at full stretch (upper arm + forearm + wrist) [m].
UR5_REACH = 0.425 + 0.39225 + 0.09465 + 0.0823
#: Height of the UR5 shoulder-lift axis above ``base_link`` [m].
SHOULDER_HEIGHT = 0.089159
#: A comfortable elbow-up configuration to start inverse kinematics from [rad].
READY_Q = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])
READY_Q.setflags(write=False)
_URDF_SUFFIX = "robots/ur_description/urdf/ur5_robot.urdf"


def ur5_urdf_path() -> Path:
    """The UR5 URDF shipped by the installed ``example-robot-data`` package (found via its file list)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as err:
        raise RobotError("the UR5 model needs the 'example-robot-data' package: "
                         "pip install example-robot-data"
                         ) from err
    for entry in dist.files or ():
        if str(entry).endswith(_URDF_SUFFIX):
            path = Path(str(dist.locate_file(entry))).resolve()
            if path.is_file():
                return path
    raise RobotError(f"example-robot-data {dist.version} is installed but has no file ending in "
                     f"'{_URDF_SUFFIX}': reinstall it (pip install --force-reinstall example-robot-data)")


def ur5_collision_mesh_dir() -> Path:
    """The folder of the UR5's STL collision meshes (the ``.dae`` visuals do not load in MuJoCo)."""
    return ur5_urdf_path().parent.parent / "meshes" / "ur5" / "collision"


def pose(position: object = (0.0, 0.0, 0.0), rotation: object | None = None) -> Array:
    """A 4×4 pose from a position [m] and a rotation matrix (default identity), validated."""
    p = np.asarray(position, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise RobotError(f"a position must be 3 finite numbers [m], got {position!r}")
    T = np.eye(4)
    T[:3, :3] = np.eye(3) if rotation is None else check_rotation(rotation)
    T[:3, 3] = p
    return T


def _default_mount() -> Array:
    # Optical axis along the flange z axis, 4 cm in front of the flange, image x along the flange x.
    return pose((0.0, 0.0, 0.04))


@dataclass(frozen=True)
class ArmRig:
    """The arm, where it stands and where its camera sits.

    Attributes:
        T_world_base: (4, 4) pose of the URDF ``base_link`` in the world [m].
        T_flange_camera: (4, 4) pose of the camera (computer-vision axes) in the ``flange_frame`` [m].
        joints: the actuated joints' names, base to wrist, in the order of q and q̇.
        flange_frame: the URDF frame the camera is mounted on.
        reach_m: shoulder-lift axis to flange at full stretch [m].
        shoulder_height_m: height of the shoulder-lift axis above ``base_link`` [m].
    """

    T_world_base: Array = field(default_factory=lambda: pose())
    T_flange_camera: Array = field(default_factory=_default_mount)
    joints: tuple[str, ...] = UR5_JOINTS
    flange_frame: str = FLANGE_FRAME
    reach_m: float = UR5_REACH
    shoulder_height_m: float = SHOULDER_HEIGHT

    def __post_init__(self) -> None:
        for name in ("T_world_base", "T_flange_camera"):
            T = np.array(getattr(self, name), dtype=float)
            if T.shape != (4, 4) or not np.allclose(T[3], [0, 0, 0, 1]):
                raise RobotError(f"{name} must be a (4, 4) homogeneous transform, got shape {T.shape}")
            pose(T[:3, 3], T[:3, :3])
            T.setflags(write=False)
            object.__setattr__(self, name, T)

    def urdf_path(self) -> Path:
        """The arm's URDF (the UR5's, from ``example-robot-data``)."""
        return ur5_urdf_path()

    def collision_mesh_dir(self) -> Path:
        """The folder of the arm's STL collision meshes."""
        return ur5_collision_mesh_dir()
