"""Files the cell is built from: the UR5 URDF prepared for MuJoCo, and the trihedron part's MJCF."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from vs_lines.arm import ur5_collision_mesh_dir, ur5_urdf_path
from vs_lines.cell.errors import CellError
from vs_lines.resources import data_dir

_PART_FILE = "trihedron.xml"


def ur5_urdf_for_mujoco() -> str:
    """The UR5 URDF as text MuJoCo 4 compiles: ``.dae`` visuals dropped (they do not load), the STL collision
    meshes found by base name (``strippath``) in the installed package, static bodies kept (``fusestatic``
    would remove ``tool0``)."""
    root = ET.parse(ur5_urdf_path()).getroot()
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
    for mesh in root.iter("mesh"):
        mesh.set("filename", Path(mesh.get("filename", "")).name)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", meshdir=str(ur5_collision_mesh_dir()), strippath="true",
                  fusestatic="false", discardvisual="false", balanceinertia="true")
    return ET.tostring(root, encoding="unicode")


def part_model_path() -> Path:
    """``models/trihedron.xml`` of the checkout, or of the installed wheel (see :mod:`vs_lines.resources`)."""
    path = data_dir("models") / _PART_FILE
    if not path.is_file():
        raise CellError(f"the part model {_PART_FILE} is missing from {path.parent}: reinstall vs-lines")
    return path
