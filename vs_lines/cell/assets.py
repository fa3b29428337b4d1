"""Files the cell is built from: the arm's URDF or MJCF prepared for MuJoCo, and the trihedron part's MJCF."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from vs_lines.cell.errors import CellError
from vs_lines.model.arm import ArmRig
from vs_lines.model.resources import data_dir

_PART_FILE = "trihedron.xml"


def arm_for_mujoco(rig: ArmRig) -> str:
    """The arm's model text for ``MjSpec.from_string``: an MJCF's ``rig.chain.text`` as it is (already stripped
    of what the cell adds itself, :mod:`vs_lines.model.mjcf`), a URDF's through :func:`urdf_for_mujoco`."""
    return rig.chain.text if rig.chain.format == "mjcf" else urdf_for_mujoco(rig)


def urdf_for_mujoco(rig: ArmRig) -> str:
    """The arm's URDF (``rig.chain.text``: off-chain joints locked, mesh paths absolute) as text MuJoCo 4
    compiles: visuals dropped (``.dae`` meshes do not load; the STL collision meshes are drawn), static bodies
    kept (``fusestatic`` would remove the flange frame ``tool0``)."""
    root = ET.fromstring(rig.chain.text)
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", fusestatic="false", discardvisual="false", balanceinertia="true")
    return ET.tostring(root, encoding="unicode")


def part_model_path() -> Path:
    """``models/trihedron.xml`` of the checkout, or of the installed wheel (see :mod:`vs_lines.model.resources`)."""
    path = data_dir("models") / _PART_FILE
    if not path.is_file():
        raise CellError(f"the part model {_PART_FILE} is missing from {path.parent}: reinstall vs-lines")
    return path
