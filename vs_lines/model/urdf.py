"""An arm's URDF read as a plain value: the serial chain from the root link to the flange frame, its actuated
joints, their torque and velocity limits, the shoulder, the reach, and the one URDF text both the MuJoCo cell
and the Pinocchio model are built from.

Frames and units: a joint's ``<origin xyz rpy>`` is its pose in its parent link [m, rad], R = Rz(yaw) Ry(pitch)
Rx(roll) (the URDF convention); the chain's poses at q = 0 are in the root link's frame (the arm's ``base``).

The arm's joints are the movable joints (revolute, continuous, prismatic) on the path from the root link to the
flange; every other movable joint (a gripper's fingers) is *locked*: written back as a fixed joint at its zero
position, so neither MuJoCo nor Pinocchio gives it a degree of freedom and q holds the arm's joints only. A
continuous joint of the arm becomes a revolute one with the range [−2π, 2π] (one coordinate per joint).

Numpy and the standard library only: :mod:`vs_lines.cell` and :mod:`vs_lines.robot` both read it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

import numpy as np

from vs_lines.errors import RobotError
from vs_lines.geometry.se3 import so3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.model.chain import ArmChain, check_mesh, missing_flange, read_root

MOVABLE = ("revolute", "continuous", "prismatic")
#: A ``package://example-robot-data/...`` mesh URI resolves under this package's share folder.
_PACKAGE_PREFIX = "package://"


#: The chain a URDF gives (the name this module has always exported).
UrdfChain = ArmChain


def _origin(joint: ET.Element) -> Array:
    """The joint's pose (4, 4) in its parent link at q = 0 [m].

    Raises:
        RobotError: an ``xyz`` or ``rpy`` that is not three finite numbers, naming the joint.
    """
    origin = joint.find("origin")
    xyz, rpy = (_numbers(joint, "origin", key, origin.get(key, "0 0 0") if origin is not None else "0 0 0", 3)
                for key in ("xyz", "rpy"))
    T = np.eye(4)
    roll, pitch, yaw = np.diag(rpy)
    T[:3, :3] = so3_exp(yaw) @ so3_exp(pitch) @ so3_exp(roll)
    T[:3, 3] = xyz
    return T


def _resolve_mesh(filename: str, urdf: Path, source: str) -> str:
    """A mesh path MuJoCo can open: ``package://NAME/rest`` as ``rest`` under the first folder above the URDF
    that holds it (example-robot-data's layout), a relative path from the URDF's folder.

    Raises:
        RobotError: naming the mesh, when no such regular file exists or it is not named as a mesh.
    """
    check_mesh(Path(filename), source, f"its mesh {filename!r}")
    if filename.startswith(_PACKAGE_PREFIX):
        rest = Path(filename[len(_PACKAGE_PREFIX):]).parts[1:]  # drop the package name
        candidates = [folder.joinpath(*rest) for folder in urdf.parents] if ".." not in rest else []
    else:
        candidates = [urdf.parent / filename]  # an absolute filename stays itself
    for candidate in candidates:
        if candidate.is_file():
            return str(candidate.resolve())
    raise RobotError(f"{source}: its mesh {filename!r} is not found (looked next to the URDF and in the "
                     "folders above it)")


def _numbers(joint: ET.Element, tag: str, key: str, text: str, count: int) -> Array:
    """``count`` finite numbers from ``text``, the ``key`` attribute of the joint's ``<tag>``.

    Raises:
        RobotError: naming the joint, the element and the text.
    """
    try:
        values = np.array(text.split(), dtype=float)
    except ValueError:
        values = np.array([])
    if values.size != count or not np.all(np.isfinite(values)):
        raise RobotError(f"joint {joint.get('name')!r}: <{tag} {key}={text!r}> must be {count} finite numbers")
    return values


def _check_numbers(root: ET.Element, source: str) -> None:
    """Every joint's origin and limits are finite numbers (MuJoCo and Pinocchio read them too, less kindly).

    Raises:
        RobotError: naming the file, the joint and the attribute.
    """
    try:
        for joint in root.findall("joint"):
            _origin(joint)
            for attribute in ("effort", "velocity", "lower", "upper"):
                limit = joint.find("limit")
                if limit is not None and limit.get(attribute) is not None:
                    _numbers(joint, "limit", attribute, limit.get(attribute, ""), 1)
    except RobotError as exc:
        raise RobotError(f"{source}: {exc}") from None


def _chain(root: ET.Element, flange: str, source: str) -> list[ET.Element]:
    """The joints from the root link to the ``flange`` link, root first.

    Raises:
        RobotError: a joint without its parent or child link, or joints that form a cycle, naming the joint.
    """
    links = [link.get("name", "") for link in root.findall("link")]
    if flange not in links:
        raise missing_flange(flange, source, "link", "links", links)
    parent_joint = {_link(joint, "child", links, source): joint for joint in root.findall("joint")}
    chain, link = [], flange
    while link in parent_joint:
        joint = parent_joint[link]
        if joint in chain:  # the walk to the root came back: it would never end
            raise RobotError(f"{source}: its joints form a cycle through joint {joint.get('name')!r}; a URDF is a "
                             "tree (each link the child of at most one joint, none its own ancestor)")
        chain.append(joint)
        link = _link(joint, "parent", links, source)
    return chain[::-1]


def _link(joint: ET.Element, role: str, links: list[str], source: str) -> str:
    """The joint's ``<parent>`` or ``<child>`` link, which the file must declare.

    Raises:
        RobotError: a missing element or an undeclared link, naming the joint.
    """
    element = joint.find(role)
    name = element.get("link") if element is not None else None
    if name is None or name not in links:
        what = f"link {name!r} is not a <link> of the file" if name is not None else f"<{role} link=...> is missing"
        raise RobotError(f"{source}: joint {joint.get('name')!r}: its {role} {what}")
    return name


@lru_cache(maxsize=16)
def read_chain(path: Path, flange_frame: str, name: str) -> UrdfChain:
    """The chain of the URDF at ``path`` up to ``flange_frame``; ``name`` (the arm's) goes into messages.

    Raises:
        RobotError: an unreadable file, a missing flange frame (with the closest link name), fewer than six
            joints on the chain, joints in a cycle or without their links, a non-numeric attribute, a mesh
            outside the model's folder.
    """
    source = f"the {name} model {path}"
    root = read_root(path, source, "robot", "a URDF")
    _check_numbers(root, source)
    chain = _chain(root, flange_frame, source)
    joints = [j for j in chain if j.get("type") in MOVABLE]
    if len(joints) < 6:
        raise RobotError(f"{source} has {len(joints)} movable joints between its root and {flange_frame!r}; "
                         "the camera needs at least 6 to take any pose")
    on_chain = {j.get("name") for j in joints}
    locked = [j for j in root.findall("joint") if j.get("type") in MOVABLE and j.get("name") not in on_chain]
    for joint in locked:
        joint.set("type", "fixed")
        for tag in ("mimic", "limit", "axis", "dynamics", "safety_controller"):
            for child in joint.findall(tag):
                joint.remove(child)
    for mesh in root.iter("mesh"):
        mesh.set("filename", _resolve_mesh(mesh.get("filename", ""), path, source))
    for joint in joints:
        if joint.get("type") == "continuous":  # Pinocchio would give it two coordinates (cos, sin)
            joint.set("type", "revolute")
            limit = joint.find("limit")
            limit = ET.SubElement(joint, "limit") if limit is None else limit
            limit.set("lower", f"{-2 * np.pi!r}")
            limit.set("upper", f"{2 * np.pi!r}")
    T = np.eye(4)
    for joint in chain[: chain.index(joints[1]) + 1]:
        T = T @ _origin(joint)
    after_shoulder = chain[chain.index(joints[1]) + 1:]
    torque, speed = (_limit(joints, attribute) for attribute in ("effort", "velocity"))
    return ArmChain(path=path, flange_frame=flange_frame, joints=tuple(str(j.get("name")) for j in joints),
                     locked=tuple(str(j.get("name")) for j in locked), effort=torque,
                     shoulder_height_m=float(T[2, 3]),
                     reach_m=float(sum(np.linalg.norm(_origin(j)[:3, 3]) for j in after_shoulder)),
                     text=ET.tostring(root, encoding="unicode"), velocity=speed)


def _limit(joints: list[ET.Element], attribute: str) -> Array:
    """(n,) read-only: each joint's ``<limit attribute>``, NaN where it has none.

    Raises:
        RobotError: a limit that is not a finite number ≥ 0, naming the joint.
    """
    values = []
    for joint in joints:
        limit = joint.find("limit")
        text = limit.get(attribute) if limit is not None else None
        value = np.nan if text is None else float(_numbers(joint, "limit", attribute, text, 1)[0])
        if value < 0:
            raise RobotError(f"joint {joint.get('name')!r}: <limit {attribute}={text!r}> must be ≥ 0")
        values.append(value)
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array
