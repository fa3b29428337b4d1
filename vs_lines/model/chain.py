"""An arm's serial chain as read from its model file (a URDF, :mod:`vs_lines.model.urdf`, or an MJCF,
:mod:`vs_lines.model.mjcf`): the plain value both the MuJoCo cell and the Pinocchio model build from.

Numpy only: :mod:`vs_lines.cell` and :mod:`vs_lines.robot` both read it.
"""

from __future__ import annotations

import difflib
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from vs_lines.errors import RobotError
from vs_lines.geometry.vectors import Array


def read_root(path: Path, source: str, tag: str, language: str) -> ET.Element:
    """The root element of the model file at ``path``, which must be ``<tag>``; ``source`` names the file and
    the arm in messages, ``language`` the format with its article (``a URDF``, ``an MJCF``).

    Raises:
        RobotError: an unreadable file, or another root element.
    """
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise RobotError(f"{source} cannot be read as {language}: {exc}") from None
    if root.tag != tag:
        raise RobotError(f"{source} is not {language} (its root element is <{root.tag}>, not <{tag}>)")
    return root


@dataclass(frozen=True)
class ArmChain:
    """The serial chain of an arm's model file, root to flange frame.

    Attributes:
        path: the model file.
        flange_frame: the frame the tools are mounted on (a URDF link; an MJCF body or site).
        joints: the actuated joints, root to flange, in the order of q.
        locked: the movable joints off the chain, made fixed at their zero (reference) position.
        effort: (n,) the joints' torque limits [N m] (force for a prismatic joint [N]); NaN: none given.
        shoulder_height_m: height above the root frame of the second joint's origin at q = 0 (the shoulder).
        reach_m: an upper bound of the flange's distance from the second joint's origin (the chain's length
            beyond the shoulder).
        text: the model with the locked joints fixed, every asset path made absolute, and (MJCF) what the cell
            adds itself stripped; both MuJoCo and Pinocchio build from it.
        velocity: (n,) the joints' velocity limits [rad/s] (m/s for a prismatic joint) read from the file; NaN
            where it gives none.
        format: ``"urdf"`` or ``"mjcf"``, the language of ``text``.
    """

    path: Path
    flange_frame: str
    joints: tuple[str, ...]
    locked: tuple[str, ...]
    effort: Array
    shoulder_height_m: float
    reach_m: float
    text: str
    velocity: Array
    format: Literal["urdf", "mjcf"] = "urdf"


#: The mesh formats a model's meshes may have: MuJoCo's (STL, OBJ, MSH, PLY) and a URDF's visual COLLADA.
MESH_SUFFIXES = (".stl", ".obj", ".msh", ".ply", ".dae")


def check_mesh(file: Path, source: str, what: str) -> None:
    """A model's mesh must be named as one (:data:`MESH_SUFFIXES`): a model that points at another file (a
    system file, ``/etc/passwd``) is refused before MuJoCo reads it.

    Raises:
        RobotError: naming ``what`` (``its mesh 'x'``) and the formats.
    """
    if file.suffix.lower() not in MESH_SUFFIXES:
        raise RobotError(f"{source}: {what} is not a mesh file (its name must end in "
                         f"{', '.join(MESH_SUFFIXES)})")


def missing_flange(flange: str, source: str, kind: str, plural: str, names: list[str]) -> RobotError:
    """The error for a ``flange_frame`` the file lacks: ``kind`` says what a frame is in that file (``link``;
    ``plural``: ``links``), the closest of ``names`` is offered, all of them listed; its field is
    ``flange_frame``."""
    close = difflib.get_close_matches(flange, names, n=1)
    hint = f"did you mean {close[0]!r}? " if close else ""
    error = RobotError(f"flange_frame = {flange!r}: {source} has no such frame ({kind}); {hint}"
                       f"its {plural} are {', '.join(names)}")
    error.field = "flange_frame"
    return error
