"""The arm's description, a plain value shared by the MuJoCo cell and the Pinocchio model: the arm's model file
(a name from ``example-robot-data``, a URDF or an MJCF path), its flange frame, the joints, limits and reach read
from that file (:mod:`vs_lines.model.urdf`, :mod:`vs_lines.model.mjcf`), its base pose and the camera mount.
The default is the UR5.

Frames (all 4×4 homogeneous matrices, ``T_ab`` maps coordinates in b to a, X_a = R_ab X_b + t_ab, metres):

==================  ==========================================================================================
``world``           the cell frame, z up, floor at z = 0
``base``            the URDF's root link (``base_link`` of a UR, ``panda_link0`` of the Panda); an MJCF's world
``flange``          the frame the tools are mounted on (``tool0`` of a UR, z out of the flange): a URDF link,
                    an MJCF body or site
``camera``          the eye-in-hand camera, computer-vision axes: x right, y down, z forward (optical axis)
==================  ==========================================================================================

Numpy only: both :mod:`vs_lines.cell` (MuJoCo) and :mod:`vs_lines.robot` (Pinocchio) build from this, so
neither imports the other (docs/architecture.md); they meet in :mod:`vs_lines.plants`.
"""

from __future__ import annotations

import difflib
import importlib.metadata
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from vs_lines.errors import RobotError
from vs_lines.geometry.line import check_rotation
from vs_lines.geometry.se3 import so3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.model.chain import ArmChain
from vs_lines.model.mjcf import read_mjcf_chain
from vs_lines.model.urdf import read_chain

#: The six actuated joints of the UR5, base to wrist, in the order of q and q̇.
UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
              "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
#: The URDF frame the camera is mounted on, on a UR.
FLANGE_FRAME = "tool0"
#: A comfortable elbow-up configuration of a UR to start inverse kinematics from [rad].
READY_Q = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])
READY_Q.setflags(write=False)
#: The Panda's ready pose (franka_ros's), elbow up, hand down [rad].
PANDA_READY_Q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
PANDA_READY_Q.setflags(write=False)


class NamedArm(NamedTuple):
    """An arm of ``example-robot-data``: its URDF (path inside the package), flange frame, ready pose, the name
    messages give it, and the camera's roll on the flange about its z axis [deg] (the default mount's)."""

    urdf: str
    flange_frame: str
    ready_q: Array
    label: str
    mount_roll_deg: float = 0.0


#: The arms ``[robot] model`` names. The Panda's flange is its hand's tool point (``panda_hand_tcp``, 10 cm
#: beyond the hand's palm): a camera mounted on ``panda_link8`` would sit inside the hand. Its camera is rolled
#: by 180° on that frame: with image x along the hand's x, the `complex` scenario's start is the taught view
#: turned past the wrist's range (joint 6 ≥ −1°), and servoing would need a wrist flip; rolled, the straight
#: path between the two stays ≥ 0.5 rad inside every joint range.
ARMS = {
    "ur3": NamedArm("robots/ur_description/urdf/ur3_robot.urdf", FLANGE_FRAME, READY_Q, "UR3"),
    "ur5": NamedArm("robots/ur_description/urdf/ur5_robot.urdf", FLANGE_FRAME, READY_Q, "UR5"),
    "ur10": NamedArm("robots/ur_description/urdf/ur10_robot.urdf", FLANGE_FRAME, READY_Q, "UR10"),
    "panda": NamedArm("robots/panda_description/urdf/panda.urdf", "panda_hand_tcp", PANDA_READY_Q, "Panda", 180.0),
}
DEFAULT_ARM = "ur5"
#: The model file suffixes ``[robot] model`` reads as a path.
MODEL_SUFFIXES = (".urdf", ".xml", ".mjcf")


def example_robot_data_file(suffix: str) -> Path:
    """A file of the installed ``example-robot-data`` package whose path ends in ``suffix`` (via its file list)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as err:
        raise RobotError("the arm models need the 'example-robot-data' package: "
                         "pip install example-robot-data"
                         ) from err
    for entry in dist.files or ():
        if str(entry).endswith(suffix):
            path = Path(str(dist.locate_file(entry))).resolve()
            if path.is_file():
                return path
    raise RobotError(f"example-robot-data {dist.version} is installed but has no file ending in "
                     f"'{suffix}': reinstall it (pip install --force-reinstall example-robot-data)")


def ur5_urdf_path() -> Path:
    """The UR5 URDF shipped by the installed ``example-robot-data`` package."""
    return example_robot_data_file(ARMS["ur5"].urdf)


def ur5_collision_mesh_dir() -> Path:
    """The folder of the UR5's STL collision meshes (the ``.dae`` visuals do not load in MuJoCo)."""
    return ur5_urdf_path().parent.parent / "meshes" / "ur5" / "collision"


def model_file(model: str) -> tuple[str, Path]:
    """The arm's name in messages and its model file for ``[robot] model``: a name of :data:`ARMS`, or a path to
    a URDF or MJCF file (:data:`MODEL_SUFFIXES`; its name is the file's stem).

    Raises:
        RobotError: an unknown name (with the closest one), a missing file, another file type.
    """
    if model in ARMS:
        return ARMS[model].label, example_robot_data_file(ARMS[model].urdf)
    path = Path(model).expanduser()
    if path.suffix.lower() in MODEL_SUFFIXES:
        if not path.is_file():
            raise _model_error(model, f"no such {'URDF' if path.suffix.lower() == '.urdf' else 'MJCF'} file")
        return path.stem, path.resolve()
    close = difflib.get_close_matches(model.lower(), ARMS, n=1)
    hint = f"did you mean {close[0]!r}? " if close else ""
    raise _model_error(model, f"not a known arm; {hint}give one of {', '.join(ARMS)} or a path to a .urdf or "
                              ".xml (MJCF) file")


def read_model(path: Path, flange_frame: str, name: str) -> ArmChain:
    """The chain of the model file at ``path``: a URDF (root element ``<robot>``) by :mod:`vs_lines.model.urdf`, an
    MJCF (``<mujoco>``) by :mod:`vs_lines.model.mjcf`, whatever its suffix.

    Raises:
        RobotError: an unreadable file or another root element, or any value the readers cannot use (a
            non-numeric attribute), naming the file.
    """
    try:
        root = ET.parse(path).getroot()  # whole: an iterparse left open is closed by a finaliser, later
    except (OSError, ET.ParseError) as exc:
        raise RobotError(f"the {name} model {path} cannot be read: {exc}") from None
    readers: dict[str, Callable[[Path, str, str], ArmChain]] = {"robot": read_chain, "mujoco": read_mjcf_chain}
    if root.tag not in readers:
        raise RobotError(f"the {name} model {path} is neither a URDF nor an MJCF (its root element is "
                         f"<{root.tag}>, not <robot> or <mujoco>)")
    try:
        return readers[root.tag](path, flange_frame, name)
    except RobotError:
        raise
    except (ValueError, TypeError, KeyError, IndexError, AttributeError) as exc:  # a value the reader cannot use
        raise RobotError(f"the {name} model {path} cannot be read: {exc}") from None


def velocity_limits(chain: ArmChain, given: ArrayLike, name: str) -> Array:
    """(n,) joint velocity limits [rad/s; m/s for a slide]: ``given`` (one number > 0 for every joint, or one
    per joint), else the model file's (:attr:`ArmChain.velocity`).

    Raises:
        RobotError: ``given`` is not positive finite numbers of the right count, or the file gives no limit for
            some joint and ``given`` is empty (an MJCF without velocity actuators): the message says what to add.
    """
    values = np.array(given, dtype=float) if np.size(given) else np.array(chain.velocity, dtype=float)
    n = len(chain.joints)
    if np.size(given) and (values.shape not in ((), (1,), (n,)) or not np.all(np.isfinite(values) & (values > 0))):
        error = RobotError(f"velocity_limit = {np.asarray(given).tolist()!r}: must be one number > 0 or {n} numbers "
                           f"> 0 [rad/s], one per joint of the {name} ({', '.join(chain.joints)})")
        error.field = "velocity_limit"
        raise error
    values = np.broadcast_to(values, (n,)).copy()
    missing = [joint for joint, value in zip(chain.joints, values, strict=True) if not np.isfinite(value)]
    if missing:
        error = RobotError(f"velocity_limit is needed: the {name} model {chain.path} gives no velocity limit for "
                           f"{', '.join(missing)} (an MJCF has none unless a <velocity> actuator's ctrlrange "
                           "sets it); add [robot] velocity_limit = 3.14 [rad/s] (one number for every joint, "
                           f"or {n}, one per joint)")
        error.field = "velocity_limit"
        raise error
    values.setflags(write=False)
    return values


def _model_error(model: str, why: str) -> RobotError:
    """``model = 'NAME': why``, an error about the ``model`` field."""
    error = RobotError(f"model = {model!r}: {why}")
    error.field = "model"
    return error


def pose(position: object = (0.0, 0.0, 0.0), rotation: object | None = None) -> Array:
    """A 4×4 pose from a position [m] and a rotation matrix (default identity), validated."""
    p = np.asarray(position, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise RobotError(f"a position must be 3 finite numbers [m], got {position!r}")
    T = np.eye(4)
    T[:3, :3] = np.eye(3) if rotation is None else check_rotation(rotation)
    T[:3, 3] = p
    return T


def default_mount(roll_deg: float = 0.0) -> Array:
    """T_flange_camera (4, 4): the optical axis along the flange z axis, 4 cm in front of the flange, image x
    along the flange x turned by ``roll_deg`` about z."""
    return pose((0.0, 0.0, 0.04), so3_exp(np.array([0.0, 0.0, np.radians(roll_deg)])))


@dataclass(frozen=True)
class ArmRig:
    """The arm, where it stands and where its camera sits.

    Attributes:
        T_world_base: (4, 4) pose of the URDF's root link in the world [m].
        T_flange_camera: (4, 4) pose of the camera (computer-vision axes) in the ``flange_frame`` [m]; empty for
            the named arm's :func:`default_mount` (a URDF path's: roll 0).
        model: a name of :data:`ARMS` (``ur3``, ``ur5``, ``ur10``, ``panda``) or a path to a URDF or MJCF file.
        flange_frame: the URDF link (MJCF body or site) the camera is mounted on; "" for the named arm's
            (``tool0`` on a UR, ``tool0`` for a path).
        ready_q: the joint configuration inverse kinematics starts from [rad]; empty for the named arm's
            (q = 0 for a path, clipped into the joint ranges by the inverse kinematics).
        velocity_limit: the joints' velocity limits [rad/s]: one number for all, or one per joint; empty for
            the model file's (:func:`velocity_limits`; an MJCF has them only from velocity actuators). Stored
            as (n,).

    ``name`` is the arm's in messages (``UR5``, ``Panda``, a URDF's file stem); ``chain`` is what was read from
    the model file (:class:`vs_lines.model.chain.ArmChain`: the torque limits ``effort`` and the model ``text`` both
    the cell and the Pinocchio model build from), of which ``joints``, ``reach_m`` and ``shoulder_height_m``
    are shorthands.
    """

    T_world_base: Array = field(default_factory=lambda: pose())
    T_flange_camera: Array = field(default_factory=lambda: np.zeros(0))
    model: str = DEFAULT_ARM
    flange_frame: str = ""
    ready_q: Array = field(default_factory=lambda: np.zeros(0))
    velocity_limit: Array = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        named = ARMS.get(self.model) if isinstance(self.model, str) else None
        if np.size(self.T_flange_camera) == 0:
            object.__setattr__(self, "T_flange_camera", self.default_mount())
        for name in ("T_world_base", "T_flange_camera"):
            T = np.array(getattr(self, name), dtype=float)
            if T.shape != (4, 4) or not np.allclose(T[3], [0, 0, 0, 1]):
                raise RobotError(f"{name} must be a (4, 4) homogeneous transform, got shape {T.shape}")
            pose(T[:3, 3], T[:3, :3])
            T.setflags(write=False)
            object.__setattr__(self, name, T)
        if not isinstance(self.model, str) or not self.model:
            raise RobotError(f"robot model must be a name ({', '.join(ARMS)}) or a URDF or MJCF path, "
                             f"got {self.model!r}")
        name, path = model_file(self.model)
        flange = self.flange_frame or (named.flange_frame if named else FLANGE_FRAME)
        object.__setattr__(self, "flange_frame", flange)
        object.__setattr__(self, "name", name)
        object.__setattr__(self, "chain", read_model(path, flange, name))
        object.__setattr__(self, "velocity_limit", velocity_limits(self.chain, self.velocity_limit, name))
        ready = np.array(self.ready_q, dtype=float)
        if ready.size == 0:
            ready = named.ready_q if named else np.zeros(len(self.joints))
        if ready.shape != (len(self.joints),) or not np.all(np.isfinite(ready)):
            raise RobotError(f"ready_q of the {name} must be {len(self.joints)} finite joint positions [rad] "
                             f"({', '.join(self.joints)}), got {self.ready_q!r}")
        ready.setflags(write=False)
        object.__setattr__(self, "ready_q", ready)

    def default_mount(self) -> Array:
        """The camera mount this arm gets unless told another: :func:`default_mount` with the named arm's roll
        (0 for a URDF path)."""
        named = ARMS.get(self.model) if isinstance(self.model, str) else None
        return default_mount(named.mount_roll_deg if named else 0.0)

    name: str = field(init=False, default="", compare=False)
    chain: ArmChain = field(init=False, repr=False, compare=False, default=None)  # type: ignore[assignment]

    @property
    def joints(self) -> tuple[str, ...]:
        """The actuated joints' names, root to flange, in the order of q and q̇."""
        return self.chain.joints

    @property
    def reach_m(self) -> float:
        """Upper bound of the flange's distance from the shoulder [m] (:class:`vs_lines.model.chain.ArmChain`)."""
        return self.chain.reach_m

    @property
    def shoulder_height_m(self) -> float:
        """Height of the shoulder above the root link [m]."""
        return self.chain.shoulder_height_m

    def urdf_path(self) -> Path:
        """The arm's model file (a URDF, or an MJCF: ``chain.format``)."""
        return self.chain.path
