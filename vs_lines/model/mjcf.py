"""An arm's MJCF (MuJoCo's XML) read as a plain value: the serial chain from the arm's top body to the flange
(a body or a site), its joints, their velocity and torque limits, the shoulder, the reach, and the one MJCF text
both the MuJoCo cell and the Pinocchio model are built from.

Frames and units: a body's ``pos`` and orientation (``quat`` w x y z, ``axisangle``, ``euler`` in
``<compiler eulerseq>``, ``xyaxes``, ``zaxis``) are its pose in its parent body [m]; angles are in
``<compiler angle>`` (MJCF's default: degrees). The arm's ``base`` is its top body (the ``<worldbody>`` child
that holds the flange), as a URDF's root link: Pinocchio's MJCF parser makes that body its root and drops its
pose in the file, so the text drops it too, and ``[robot] base_position`` / ``base_rotation_vector`` place it.

What the text keeps: the arm's body tree (the ``<worldbody>`` child that holds the flange) with its geoms,
sites, cameras and inertias, ``<compiler>`` (asset folders resolved into absolute paths), ``<default>`` and
``<asset>``. What it drops, because the cell adds its own or because it would break once joints are locked:
every other ``<worldbody>`` child (floors, other bodies), every light (they may cast shadows, which draw edges
that are not seams), ``<actuator>`` (the cell adds one velocity servo per joint), ``<sensor>``, ``<tendon>``,
``<equality>``, ``<contact>``, ``<keyframe>``, ``<option>``, ``<visual>``, ``<statistic>``, ``<size>``,
``<custom>``.

The arm's joints are the hinge and slide joints on the bodies from the top body to the flange's body; every
other joint of the arm's tree (a gripper's fingers) is *locked*: removed, so its body stays where the file puts
it (the joint at its reference position ``ref``, 0 by default) for MuJoCo and Pinocchio alike. An unlimited
hinge of the arm gets the range [−2π, 2π] (one coordinate per joint). Velocity limits: MJCF has none; they are
read from the velocity actuators' ``ctrlrange`` (``<velocity>``, ``<intvelocity>``, or a ``<general>`` written
as a velocity servo; divided by the ``gear``) before the actuators are dropped, NaN for a joint with none.
Torque limits: the joint's ``actuatorfrcrange``.

Not read: ``<include>`` (flatten the file first: ``mujoco.MjSpec.from_file(PATH).to_xml()``); a ``<frame>``,
``<replicate>`` or ``<attach>`` on the path to the flange (fold its pose into the bodies inside it); a ball or
free joint on the chain.

Numpy and the standard library only: :mod:`vs_lines.cell` and :mod:`vs_lines.robot` both read it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from vs_lines.errors import RobotError
from vs_lines.geometry.se3 import so3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.model.chain import ArmChain, check_mesh, missing_flange, read_root

#: Top-level sections the text drops (see the module's docstring).
DROPPED_SECTIONS = ("actuator", "sensor", "tendon", "equality", "contact", "keyframe", "option", "visual",
                    "statistic", "size", "custom")
#: Actuators whose ``ctrlrange`` is a joint velocity [rad/s or m/s] times their gear.
VELOCITY_ACTUATORS = ("velocity", "intvelocity")
#: Every actuator element: in ``<default>`` they all set the one actuator default of their class.
_ACTUATORS = ("general", "motor", "position", "velocity", "intvelocity", "damper", "cylinder", "muscle",
              "adhesion")
#: Asset elements with a ``file`` and the ``<compiler>`` folder it is relative to (else ``assetdir``).
#: A body's pose attributes (the top body's are dropped: it is the base).
_POSE = ("pos", "quat", "axisangle", "euler", "xyaxes", "zaxis")
_ASSET_DIRS = {"mesh": "meshdir", "skin": "meshdir", "hfield": "meshdir", "texture": "texturedir"}


class _Defaults:
    """MJCF's default classes: an element's attribute is its own, else its class's, else the class's parents'
    (up to ``main``); its class is its ``class``, else the nearest ``childclass`` of the bodies around it."""

    def __init__(self, root: ET.Element) -> None:
        self.parent: dict[str, str | None] = {}
        self.values: dict[tuple[str, str], dict[str, str]] = {}
        for top in root.findall("default"):
            self._read(top, None)

    def _read(self, element: ET.Element, parent: str | None) -> None:
        name = element.get("class", "main")
        self.parent[name] = parent
        for child in element:
            if child.tag == "default":
                self._read(child, name)
            else:
                group = "actuator" if child.tag in _ACTUATORS else child.tag
                self.values.setdefault((name, group), {}).update(child.attrib)

    def get(self, element: ET.Element, attribute: str, cls: str, default: str | None = None) -> str | None:
        """``attribute`` of ``element`` in class ``cls`` (``element``'s own ``class`` wins)."""
        if attribute in element.attrib:
            return element.get(attribute)
        group = "actuator" if element.tag in _ACTUATORS else element.tag
        name: str | None = element.get("class", cls)
        while name is not None:
            values = self.values.get((name, group), {})
            if attribute in values:
                return values[attribute]
            name = self.parent.get(name)
        return default


def _numbers(text: str | None, count: int, default: tuple[float, ...]) -> Array:
    values = np.array(text.split(), dtype=float) if text is not None else np.array(default, dtype=float)
    if values.size != count:
        raise ValueError(f"expected {count} numbers, got {text!r}")
    return values


def _rotation(body: ET.Element, degree: bool, eulerseq: str) -> Array:
    """The rotation (3, 3) of ``body`` in its parent from whichever orientation attribute it has."""
    scale = np.pi / 180.0 if degree else 1.0
    if "axisangle" in body.attrib:
        axis_angle = _numbers(body.get("axisangle"), 4, ())
        return so3_exp(axis_angle[:3] / np.linalg.norm(axis_angle[:3]) * axis_angle[3] * scale)
    if "euler" in body.attrib:
        R = np.eye(3)
        for letter, angle in zip(eulerseq, _numbers(body.get("euler"), 3, ()) * scale, strict=True):
            turn = so3_exp(np.eye(3)["xyz".index(letter.lower())] * angle)
            R = R @ turn if letter.islower() else turn @ R  # lower case: axes that move with the frame
        return R
    if "xyaxes" in body.attrib:
        xy = _numbers(body.get("xyaxes"), 6, ())
        x = xy[:3] / np.linalg.norm(xy[:3])
        y = xy[3:] - (xy[3:] @ x) * x
        y /= np.linalg.norm(y)
        return np.column_stack([x, y, np.cross(x, y)])
    if "zaxis" in body.attrib:
        normal = _numbers(body.get("zaxis"), 3, ())  # the minimal rotation taking z onto it
        normal = normal / np.linalg.norm(normal)
        axis = np.cross([0.0, 0.0, 1.0], normal)
        sine = float(np.linalg.norm(axis))
        if sine < 1e-12:
            return np.eye(3) if normal[2] > 0 else np.diag([1.0, -1.0, -1.0])
        return so3_exp(axis / sine * np.arctan2(sine, normal[2]))
    quaternion = _numbers(body.get("quat"), 4, (1.0, 0.0, 0.0, 0.0))  # w x y z, not necessarily unit
    vector = quaternion[1:]
    norm = float(np.linalg.norm(vector))
    return so3_exp(vector / norm * 2.0 * np.arctan2(norm, quaternion[0])) if norm > 0 else np.eye(3)


def _flange_body(worldbody: ET.Element, flange: str, source: str) -> ET.Element:
    """The body named ``flange``, or the body holding the site named ``flange``."""
    bodies = {b.get("name", ""): b for b in worldbody.iter("body")}
    if flange in bodies:
        return bodies[flange]
    for body in [worldbody, *bodies.values()]:
        if any(site.get("name") == flange for site in body.findall("site")):
            if body is worldbody:
                break
            return body
    names = [n for n in bodies if n] + [s.get("name", "") for s in worldbody.iter("site") if s.get("name")]
    raise missing_flange(flange, source, "body or site", "bodies and sites", names)


def _chain(worldbody: ET.Element, flange_body: ET.Element, source: str) -> list[ET.Element]:
    """The bodies from the ``<worldbody>``'s child to ``flange_body``, top first."""
    parent = {child: element for element in worldbody.iter() for child in element}
    chain, element = [flange_body], parent[flange_body]
    while element is not worldbody:
        if element.tag != "body":
            raise RobotError(f"{source}: <{element.tag}> on the path to {flange_body.get('name')!r} is not read; "
                             "fold its pose into the bodies inside it")
        chain.append(element)
        element = parent[element]
    return chain[::-1]


def _class_of(body_path: list[ET.Element]) -> str:
    """The default class of an element inside the last body of ``body_path``: the nearest ``childclass``."""
    for body in reversed(body_path):
        if "childclass" in body.attrib:
            return body.get("childclass", "main")
    return "main"


def _resolve_assets(root: ET.Element, compiler: ET.Element | None, path: Path, source: str) -> None:
    """Every asset ``file`` as an absolute path (from its ``<compiler>`` folder, relative to the MJCF's
    folder), a mesh named as one; the folders are then dropped from ``<compiler>``."""
    folders = {key: path.parent / (compiler.get(key, "") if compiler is not None else "")
               for key in ("meshdir", "texturedir", "assetdir")}
    if compiler is not None and "assetdir" in compiler.attrib:
        for key in ("meshdir", "texturedir"):
            if key not in compiler.attrib:
                folders[key] = folders["assetdir"]
    for asset in root.iter("asset"):
        for element in asset:
            if "file" not in element.attrib or element.tag not in _ASSET_DIRS:
                continue
            file = Path(element.get("file", ""))
            if element.tag == "mesh":
                check_mesh(file, source, f"its mesh file {str(file)!r}")
            full = file if file.is_absolute() else folders[_ASSET_DIRS[element.tag]] / file
            if not full.is_file():
                raise RobotError(f"{source}: its {element.tag} file {str(file)!r} is not found "
                                 f"(looked in {full.parent})")
            element.set("file", str(full.resolve()))
    for key in ("meshdir", "texturedir", "assetdir"):
        if compiler is not None and key in compiler.attrib:
            del compiler.attrib[key]


def _bound(text: str | None) -> float:
    """min(|low|, |high|) of a range, NaN when there is none."""
    if text is None:
        return np.nan
    low, high = _numbers(text, 2, ())
    return float(min(abs(low), abs(high)))


def _limited(defaults: _Defaults, element: ET.Element, cls: str, flag: str, range_key: str,
             autolimits: bool) -> str | None:
    """The element's ``range_key`` if it is limited (``flag`` true, or ``auto`` with a range), else None."""
    bounds = defaults.get(element, range_key, cls)
    limited = defaults.get(element, flag, cls, "auto")
    return bounds if limited == "true" or (limited == "auto" and autolimits and bounds is not None) else None


def _velocity_limits(root: ET.Element, defaults: _Defaults, joints: list[str], autolimits: bool) -> Array:
    """(n,) per joint: the velocity actuators' ctrlrange bound / |gear| (the tightest), NaN where none."""
    limits = np.full(len(joints), np.nan)
    for section in root.findall("actuator"):
        for actuator in section:
            name = actuator.get("joint")
            if name not in joints or not _is_velocity_servo(defaults, actuator):
                continue
            ctrl = _bound(_limited(defaults, actuator, "main", "ctrllimited", "ctrlrange", autolimits))
            gear = abs(float((defaults.get(actuator, "gear", "main") or "1").split()[0]))
            i = joints.index(name)
            limits[i] = np.fmin(limits[i], ctrl / gear)
    limits.setflags(write=False)
    return limits


def _is_velocity_servo(defaults: _Defaults, actuator: ET.Element) -> bool:
    """A ``<velocity>`` or ``<intvelocity>`` actuator, or a ``<general>`` one written as a velocity servo
    (``biastype="affine"``, ``biasprm = 0 0 −kv`` with ``gainprm = kv``: force kv (ctrl − velocity)), as MuJoCo
    saves a ``<velocity>`` one."""
    if actuator.tag in VELOCITY_ACTUATORS:
        return True
    if actuator.tag != "general" or defaults.get(actuator, "biastype", "main") != "affine":
        return False
    gain = np.array((defaults.get(actuator, "gainprm", "main") or "1").split()[:1], dtype=float)
    bias = np.array(((defaults.get(actuator, "biasprm", "main") or "0") + " 0 0").split()[:3], dtype=float)
    return bool(gain[0] != 0 and bias[0] == 0 and bias[1] == 0 and bias[2] == -gain[0])


class _Joint(NamedTuple):
    """A joint of the chain: its element, its body, and the default class it falls under."""

    element: ET.Element
    body: ET.Element
    cls: str


def _chain_joints(bodies: list[ET.Element], defaults: _Defaults, degree: bool, autolimits: bool,
                  source: str) -> list[_Joint]:
    """The hinges and slides of ``bodies``, root first; an unlimited hinge is given [−2π, 2π] in the text.

    Raises:
        RobotError: a free or ball joint, an unnamed joint, a slide without a range.
    """
    joints = []
    for depth, body in enumerate(bodies):
        cls = _class_of(bodies[: depth + 1])
        where = f"{source}: body {body.get('name')!r}"
        for joint in body:
            if joint.tag == "freejoint":
                raise RobotError(f"{where} has a free joint; the arm must be fixed to the world")
            if joint.tag != "joint":
                continue
            kind = defaults.get(joint, "type", cls, "hinge")
            if kind not in ("hinge", "slide"):
                raise RobotError(f"{where}: joint {joint.get('name')!r} is a {kind} joint; the arm's joints must "
                                 "be hinges or slides (one coordinate each)")
            if not joint.get("name"):
                raise RobotError(f"{where} has a joint with no name; name it")
            if _limited(defaults, joint, cls, "limited", "range", autolimits) is None:
                if kind == "slide":
                    raise RobotError(f"{where}: slide joint {joint.get('name')!r} has no range; add "
                                     'range="LOW HIGH" [m]')
                turn = 360.0 if degree else 2 * np.pi
                joint.set("range", f"{-turn!r} {turn!r}")
                joint.set("limited", "true")
            joints.append(_Joint(joint, body, cls))
    return joints


def read_mjcf_chain(path: Path, flange_frame: str, name: str) -> ArmChain:
    """The chain of the MJCF at ``path`` up to ``flange_frame`` (a body or a site); ``name`` (the arm's) goes
    into messages. Cached while the file is unchanged (its modification time).

    Raises:
        RobotError: an unreadable file, a missing flange frame (with the closest body or site name), an
            ``<include>``, a ball or free joint or an unlimited slide on the chain, an unnamed joint, a missing
            asset file, fewer than six joints on the chain.
    """
    try:
        modified = path.stat().st_mtime_ns
    except OSError as exc:
        raise RobotError(f"the {name} model {path} cannot be read as an MJCF: {exc}") from None
    return _read(path, modified, flange_frame, name)


@lru_cache(maxsize=16)
def _read(path: Path, modified: int, flange_frame: str, name: str) -> ArmChain:
    """:func:`read_mjcf_chain` of the file as it was at time ``modified`` [ns]."""
    source = f"the {name} model {path}"
    root = read_root(path, source, "mujoco", "an MJCF")
    if root.find(".//include") is not None:
        raise RobotError(f"{source}: <include> is not read; flatten the file first: "
                         "mujoco.MjSpec.from_file(PATH).to_xml()")
    worldbody, compiler = root.find("worldbody"), root.find("compiler")
    if worldbody is None:
        raise RobotError(f"{source} has no <worldbody>")
    settings = dict(compiler.attrib) if compiler is not None else {}
    degree, eulerseq = settings.get("angle", "degree") == "degree", settings.get("eulerseq", "xyz")
    autolimits = settings.get("autolimits", "true") == "true"
    defaults = _Defaults(root)
    bodies = _chain(worldbody, _flange_body(worldbody, flange_frame, source), source)
    for key in _POSE:
        bodies[0].attrib.pop(key, None)
    joints = _chain_joints(bodies, defaults, degree, autolimits, source)
    names = [str(j.element.get("name")) for j in joints]
    if len(joints) < 6:
        raise RobotError(f"{source} has {len(joints)} movable joints between its world and {flange_frame!r}; "
                         "the camera needs at least 6 to take any pose")
    effort = np.array([_bound(_limited(defaults, j.element, j.cls, "actuatorfrclimited", "actuatorfrcrange",
                                       autolimits)) for j in joints])
    effort.setflags(write=False)
    velocity = _velocity_limits(root, defaults, names, autolimits)
    site = next((e for e in bodies[-1].findall("site") if e.get("name") == flange_frame), None)
    flange = np.zeros(3) if site is None else _numbers(defaults.get(site, "pos", _class_of(bodies)), 3, (0.0,) * 3)
    shoulder, reach = _shoulder_and_reach(bodies, joints, defaults, flange, degree, eulerseq)
    locked = _strip(root, worldbody, bodies[0], set(names))
    _resolve_assets(root, compiler, path, source)
    _unit_axes(worldbody)
    return ArmChain(path=path, flange_frame=flange_frame, joints=tuple(names), locked=tuple(locked),
                    effort=effort, shoulder_height_m=shoulder, reach_m=reach,
                    text=ET.tostring(root, encoding="unicode"), velocity=velocity, format="mjcf")


def _shoulder_and_reach(bodies: list[ET.Element], joints: list[_Joint], defaults: _Defaults, flange: Array,
                        degree: bool, eulerseq: str) -> tuple[float, float]:
    """The height of the second joint's anchor (its ``pos`` in its body) in the base (top body) frame at q = 0,
    and an upper bound of the flange's distance from it; ``flange`` is the flange's position in its body (a
    site's ``pos``, else 0). Each joint's anchor and the next one's (or the flange) are fixed in one
    body, so their distance is the same at every q; the bound is the sum of those distances from the second
    joint on (as a URDF's Σ‖xyz‖ of its joint origins)."""
    points, T = [], np.eye(4)
    for body in bodies:
        step = np.eye(4)
        step[:3, :3] = _rotation(body, degree, eulerseq)
        step[:3, 3] = _numbers(body.get("pos"), 3, (0.0, 0.0, 0.0))
        T = T @ step
        points += [T[:3, :3] @ _numbers(defaults.get(j.element, "pos", j.cls), 3, (0.0, 0.0, 0.0)) + T[:3, 3]
                   for j in joints if j.body is body]
    points.append(T[:3, :3] @ flange + T[:3, 3])
    return float(points[1][2]), float(np.linalg.norm(np.diff(points[1:], axis=0), axis=1).sum())


def _unit_axes(worldbody: ET.Element) -> None:
    """Every ``axisangle`` with a unit axis: MuJoCo normalises it, Pinocchio 4.1's MJCF parser does not."""
    for element in worldbody.iter():
        if "axisangle" in element.attrib:
            axis_angle = _numbers(element.get("axisangle"), 4, ())
            axis = axis_angle[:3] / np.linalg.norm(axis_angle[:3])
            element.set("axisangle", " ".join(repr(float(v)) for v in (*axis, axis_angle[3])))


def _strip(root: ET.Element, worldbody: ET.Element, top: ET.Element, keep: set[str]) -> list[str]:
    """Drop what the cell adds itself (see the module's docstring) and the joints of ``top``'s tree not in
    ``keep``; the names of those joints (the locked ones)."""
    for section in DROPPED_SECTIONS:
        for element in root.findall(section):
            root.remove(element)
    for element in list(worldbody):
        if element is not top:
            worldbody.remove(element)
    locked = []
    for body in top.iter("body"):
        for element in list(body):
            if element.tag == "light":
                body.remove(element)
            elif element.tag in ("joint", "freejoint") and element.get("name") not in keep:
                locked.append(element.get("name", f"(unnamed, in {body.get('name')!r})"))
                body.remove(element)
    return locked
