"""The shop-floor dressing of the cell (``[scene]``, :mod:`vs_lines.model.scenery`): plate thickness and textures,
tack welds and marker lines on the part; the fixture table, the lamps and the clutter around it.

Frames: the part's items are built in the part frame (junction at the origin, seams along +x, +y, +z, plates'
inner faces x = 0, y = 0, z = 0; ``models/trihedron.xml``), the others in the world from T_world_part.

Nothing but the part itself lies inside the part's open positive octant, where every camera the vision works
from stands (sweeps draw their starts there, §3.4): the segment from such a camera to a point of the trihedron
stays in that convex octant, so no table, clutter or lamp can come between them. They can only be seen around
the plates, as distractors.
"""

from __future__ import annotations

import mujoco
import numpy as np

from vs_lines.cell.textures import add_textured_material, plate_texture, platen_texture
from vs_lines.geometry.vectors import Array
from vs_lines.model.scenery import SceneConfig

#: The part's plate geoms (``models/trihedron.xml``) and the part axis each is normal to.
PLATES = {"plate_wall_y": 0, "plate_wall_x": 1, "plate_floor": 2}
TACK_PREFIX, MARKER_PREFIX = "tack_", "marker_"
_TACK_RADIUS, _TACK_HALF_LENGTH = 0.0035, 0.008  # [m]
_MARKER_COLOURS = ([0.93, 0.93, 0.90, 1.0], [0.95, 0.84, 0.20, 1.0], [0.85, 0.87, 0.88, 1.0])  # chalk, paint, soapstone
_SEAM_CLEARANCE = 0.05  #: [m] marker lines parallel to a seam keep at least this far from it
_BOX = mujoco.mjtGeom.mjGEOM_BOX
_BOTTLES = ((1.55, 2.3), (1.8, 2.32))  #: [m] world positions of the gas bottles


def _rng(scene: SceneConfig, purpose: int) -> np.random.Generator:
    """A generator of its own for each purpose, so that changing one item's count leaves the others alone."""
    return np.random.default_rng([scene.seed, purpose])


def plate_length(part: mujoco.MjSpec) -> float:
    """[m] from the junction to the plates' far edges, as ``models/trihedron.xml`` builds them (the seams'
    length, :data:`vs_lines.cell.truth.EDGE_LENGTH`)."""
    floor = part.geom("plate_floor")
    return float(floor.pos[0] + floor.size[0])


def dress_plates(part: mujoco.MjSpec, scene: SceneConfig, length: float | None = None) -> None:
    """Give the plates of the part's spec (not yet attached) their thickness, their side ``length`` [m] (default:
    the model's) and, when the scene has texture contrast, a mottled primer / mill-scale texture of their own
    shade (seeded)."""
    t, length = scene.plate_thickness, plate_length(part) if length is None else length
    rng = _rng(scene, 0)
    for name, normal in PLATES.items():
        geom = part.geom(name)
        size, pos = np.full(3, (length + t) / 2), np.full(3, (length - t) / 2)  # from −t to the far edge
        size[normal], pos[normal] = t / 2, -t / 2
        geom.size, geom.pos = size, pos
        if scene.texture_contrast > 0:
            rgb = np.array(part.material(name).rgba[:3])
            geom.material = add_textured_material(part, f"{name}_texture",
                                                  plate_texture(rgb, scene.texture_contrast, rng))


def add_tack_welds(part: mujoco.MjSpec, scene: SceneConfig) -> None:
    """``tack_welds`` short beads (capsules) in the corner of each seam, spread along it with a seeded jitter,
    none within 6 cm of the junction."""
    if scene.tack_welds == 0:
        return
    rng = _rng(scene, 1)
    body = part.body("part")
    part.add_material(name="tack_weld", rgba=[0.30, 0.29, 0.29, 1.0], specular=0.3, shininess=0.4)
    n, length = scene.tack_welds, plate_length(part)
    for seam in range(3):
        spread = 0.06 + (length - 0.09) * (np.arange(n) + 0.5) / n  # [m] from the junction
        along = spread + rng.uniform(-0.012, 0.012, n)
        for i, s in enumerate(along):
            centre = np.full(3, 0.45 * _TACK_RADIUS)  # sunk into both plates: a bead in the corner
            start, end = centre.copy(), centre.copy()
            start[seam], end[seam] = s - _TACK_HALF_LENGTH, s + _TACK_HALF_LENGTH
            body.add_geom(name=f"{TACK_PREFIX}{'xyz'[seam]}{i}", type=mujoco.mjtGeom.mjGEOM_CAPSULE, group=0,
                          fromto=[*start, *end], size=[_TACK_RADIUS, 0, 0], material="tack_weld")


def marker_segments(scene: SceneConfig, length: float) -> list[tuple[int, Array, Array, float]]:
    """The marker lines as (plate normal axis, start (3,), end (3,) [m, part frame, on the plate's face],
    width [m]): per plate, lines parallel to one of its two seams, at least ``_SEAM_CLEARANCE`` from it,
    starting 4–12 cm from the other seam, on plates ``length`` [m] square (seeded)."""
    rng = _rng(scene, 2)
    lines = []
    for normal in range(3):
        in_plane = [axis for axis in range(3) if axis != normal]
        for _ in range(scene.marker_lines):
            along, across = rng.permutation(in_plane)
            start, end = np.zeros(3), np.zeros(3)
            start[across] = end[across] = rng.uniform(_SEAM_CLEARANCE + 0.02, length - 0.04)
            start[along] = rng.uniform(0.04, 0.12)
            end[along] = min(start[along] + rng.uniform(0.12, 0.26), length - 0.02)
            lines.append((normal, start, end, float(rng.choice([0.003, 0.005]))))
    return lines


def add_marker_lines(part: mujoco.MjSpec, scene: SceneConfig) -> None:
    """Chalk, paint-marker and soapstone lines (thin boxes 0.4 mm proud of the plates' faces)."""
    body = part.body("part")
    for k, (normal, start, end, width) in enumerate(marker_segments(scene, plate_length(part))):
        size = np.abs(end - start) / 2 + width / 2
        size[normal] = 0.0002
        centre = (start + end) / 2
        centre[normal] = 0.0002
        body.add_geom(name=f"{MARKER_PREFIX}{k}", type=_BOX, pos=centre, size=size,
                      rgba=_MARKER_COLOURS[k % len(_MARKER_COLOURS)], group=0)


def _in_world(T_world_part: Array, lower: Array, upper: Array) -> tuple[Array, Array, Array]:
    """Centre (3,), half sizes (3,) and quaternion (4,) in the world of the part-frame box [lower, upper]."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(T_world_part[:3, :3]).ravel())
    centre = T_world_part[:3, :3] @ ((np.asarray(lower) + upper) / 2) + T_world_part[:3, 3]
    return centre, (np.asarray(upper) - lower) / 2, quat


def _part_box(spec: mujoco.MjSpec, T_world_part: Array, name: str, lower: object, upper: object,
              **style: object) -> None:
    """A world geom: the box [lower, upper] given in the part frame [m]."""
    centre, half, quat = _in_world(T_world_part, np.asarray(lower, float), np.asarray(upper, float))
    spec.worldbody.add_geom(name=name, type=_BOX, pos=centre, size=half, quat=quat, group=0, **style)


def add_table(spec: mujoco.MjSpec, T_world_part: Array, scene: SceneConfig) -> None:
    """A slotted fixture table (platen, 100 mm hole pitch) whose top carries the floor plate, on four legs."""
    top = -scene.plate_thickness  # [m] part frame: the floor plate's underside
    height = T_world_part[2, 3] + top  # [m] above the floor
    add_textured_material(spec, "platen", platen_texture(), texrepeat=(20, 20), texuniform=True, specular=0.1)
    slab = min(0.03, height)
    lower, upper = np.array([-0.35, -0.35, top - slab]), np.array([0.62, 0.62, top])
    _part_box(spec, T_world_part, "table_top", lower, upper, material="platen")
    for i, (x, y) in enumerate([(lower[0], lower[1]), (lower[0], upper[1]), (upper[0], lower[1]),
                                (upper[0], upper[1])]):
        inset = np.sign([-x, -y]) * 0.06 + [x, y]
        _part_box(spec, T_world_part, f"table_leg{i}", [inset[0] - 0.03, inset[1] - 0.03, top - height],
                  [inset[0] + 0.03, inset[1] + 0.03, top - slab], rgba=[0.20, 0.22, 0.25, 1.0])


def add_clutter(spec: mujoco.MjSpec, T_world_part: Array, scene: SceneConfig) -> None:
    """A second part (an L bracket) beyond the end of the x wall, flat bars beyond the y wall, both on the
    table and outside the part's octant; gas bottles and a welding power source on the floor."""
    t, base = scene.plate_thickness, -scene.plate_thickness
    rgb = np.array([0.50, 0.44, 0.40])  # brown shop primer, far less red than the laser (redness ≈ 25)
    add_textured_material(spec, "bracket", plate_texture(rgb, max(scene.texture_contrast, 0.03), _rng(scene, 3)))
    _part_box(spec, T_world_part, "clutter_bracket_base", [0.43, -0.33, base], [0.60, -0.07, base + t],
              material="bracket")
    _part_box(spec, T_world_part, "clutter_bracket_web", [0.43, -0.21 - t / 2, base + t],
              [0.60, -0.21 + t / 2, base + t + 0.16], material="bracket")
    scale = plate_texture(np.array([0.30, 0.32, 0.35]), 0.06, _rng(scene, 6), size=128)  # mill scale
    add_textured_material(spec, "flat_bar", scale)
    for k, (x, z) in enumerate([(-0.09, 0.0), (-0.17, 0.0), (-0.25, 0.0), (-0.13, 0.01), (-0.21, 0.01)]):
        _part_box(spec, T_world_part, f"clutter_flat_bar{k}", [x - 0.035, 0.12 + 0.02 * k, base + z],
                  [x + 0.035, 0.60, base + z + 0.01], material="flat_bar")
    for k, (x, y) in enumerate(_BOTTLES):  # chained to the hall's back wall
        spec.worldbody.add_geom(name=f"clutter_gas_bottle{k}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                pos=[x, y, 0.62], size=[0.11, 0.62, 0], rgba=[0.42, 0.45, 0.44, 1.0], group=0)
        spec.worldbody.add_geom(name=f"clutter_gas_cap{k}", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                                pos=[x, y, 1.24], size=[0.11, 0, 0], rgba=[0.15, 0.40, 0.22, 1.0], group=0)
    spec.worldbody.add_geom(name="clutter_power_source", type=_BOX, pos=[-0.35, 2.18, 0.25],
                            size=[0.16, 0.28, 0.25], rgba=[0.10, 0.25, 0.48, 1.0], group=0)


def add_hall(spec: mujoco.MjSpec, scene: SceneConfig) -> None:
    """The shop hall: a concrete floor (mottled, seeded) with yellow walkway lines, two painted walls and a
    grey sky; it replaces the clean cell's checkered floor material."""
    concrete = plate_texture(np.array([0.46, 0.45, 0.43]), 0.08, _rng(scene, 4), size=256)
    spec.material("floor").textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = add_textured_material(
        spec, "concrete", concrete)
    spec.material("floor").texrepeat = [3, 3]
    spec.add_texture(name="hall_sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=[0.55, 0.57, 0.60], rgb2=[0.18, 0.18, 0.2],
                     width=64, height=64)
    wall = plate_texture(np.array([0.62, 0.64, 0.62]), 0.04, _rng(scene, 5), size=128)
    add_textured_material(spec, "hall_wall", wall)
    for name, pos, size in (("hall_wall_back", [0.6, 2.5, 2.0], [2.5, 0.05, 2.0]),
                            ("hall_wall_side", [2.5, 0.0, 2.0], [0.05, 2.5, 2.0])):
        spec.worldbody.add_geom(name=name, type=_BOX, pos=pos, size=size, material="hall_wall", group=0)
    for k, (start, end) in enumerate((([-0.7, -0.9], [2.2, -0.9]), ([2.2, -0.9], [2.2, 2.2]),
                                      ([-0.7, 1.9], [2.2, 1.9]))):
        spec.worldbody.add_geom(name=f"hall_walkway{k}", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                                fromto=[*start, 0.0, *end, 0.0], size=[0.04, 0, 0], rgba=[0.90, 0.75, 0.10, 1.0],
                                group=0)


def add_lamps(spec: mujoco.MjSpec, target: Array) -> None:
    """Two overhead work lamps and a floor flood lamp aimed at ``target`` (3,) [m, world], their housings and
    glowing panels; no shadows (the arm's would draw edges on the plates that are not seams)."""
    spec.add_material(name="lamp_glow", rgba=[1.0, 0.97, 0.90, 1.0], emission=1.0, specular=0.0)
    lamps = (([0.55, -0.15, 1.95], 0.42), ([1.35, 1.05, 1.85], 0.30), ([1.9, -0.35, 0.75], 0.16))
    for k, (where, diffuse) in enumerate(lamps):
        position = np.array(where)
        direction = (target - position) / np.linalg.norm(target - position)
        spec.worldbody.add_light(name=f"lamp{k}", pos=position, dir=direction, castshadow=False,
                                 type=mujoco.mjtLightType.mjLIGHT_SPOT, cutoff=60.0, exponent=1.0,
                                 diffuse=[diffuse] * 3, specular=[0, 0, 0])
        spec.worldbody.add_geom(name=f"lamp{k}_housing", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                fromto=[*(position - 0.08 * direction), *position], size=[0.14, 0, 0],
                                rgba=[0.25, 0.26, 0.28, 1.0], group=0)
        spec.worldbody.add_geom(name=f"lamp{k}_panel", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                fromto=[*position, *(position + 0.005 * direction)], size=[0.12, 0, 0],
                                material="lamp_glow", group=0)
        if position[2] > 1.0:  # hanging from a boom
            spec.worldbody.add_geom(name=f"lamp{k}_cable", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                    fromto=[*(position - 0.08 * direction), position[0], position[1], 2.6],
                                    size=[0.008, 0, 0], rgba=[0.1, 0.1, 0.1, 1.0], group=0)
        else:
            spec.worldbody.add_geom(name=f"lamp{k}_stand", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                    fromto=[position[0], position[1], 0.0, *(position - 0.08 * direction)],
                                    size=[0.015, 0, 0], rgba=[0.85, 0.65, 0.10, 1.0], group=0)
