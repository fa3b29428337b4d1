"""Bent plates: the part's three plate boxes replaced by meshes of the same boxes, finely divided and displaced
by the sag field of :mod:`vs_lines.cell.seams`, so that the rendered seams (and the laser's rays) follow the
true, curved seams.

Each plate is the box [lower, upper] (part frame, from its geom's pos and size) divided into ``cells`` × ``cells``
quads in its plane and one layer through its thickness; the vertices are moved by D(p) and the mesh is drawn
with texture coordinates spread over the plate's plane (the shop's procedural textures still apply).
"""

from __future__ import annotations

import mujoco
import numpy as np

from vs_lines.cell.seams import sag_displacement
from vs_lines.geometry.vectors import Array

BENT_PREFIX = "bent_"


def _box_surface(lower: Array, upper: Array, normal: int, cells: int) -> tuple[Array, Array, Array]:
    """Vertices (m, 3), triangles (f, 3) and texture coordinates (m, 2) of the surface of the box [lower, upper]
    whose thin axis is ``normal``: a grid of (cells + 1)² vertices on each face across ``normal``, joined along
    the rim. Triangles wind counter-clockwise seen from outside."""
    a, b = [axis for axis in range(3) if axis != normal]
    grid = np.linspace(0.0, 1.0, cells + 1)
    ga, gb = np.meshgrid(grid, grid, indexing="ij")
    vertices, uv = [], []
    for side in (0, 1):
        layer = np.zeros(ga.shape + (3,))
        layer[..., a] = lower[a] + ga * (upper[a] - lower[a])
        layer[..., b] = lower[b] + gb * (upper[b] - lower[b])
        layer[..., normal] = (lower, upper)[side][normal]
        vertices.append(layer.reshape(-1, 3))
        uv.append(np.stack([ga.ravel(), gb.ravel()], axis=1))
    n = cells + 1
    index = np.arange(n * n).reshape(n, n)
    quads = np.stack([index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]], axis=-1).reshape(-1, 4)
    faces = [quads[:, [0, 2, 1]], quads[:, [0, 3, 2]]]  # the lower face, seen from below
    top = quads + n * n
    faces += [top[:, [0, 1, 2]], top[:, [0, 2, 3]]]
    rim = np.concatenate([index[:, 0], index[-1, 1:], index[-2::-1, -1], index[0, -2:0:-1]])  # around the edge
    following = np.roll(rim, -1)
    faces += [np.stack([rim, following, following + n * n], 1), np.stack([rim, following + n * n, rim + n * n], 1)]
    triangles = np.concatenate(faces)
    vertices_all = np.concatenate(vertices)
    # orient every triangle outward (the rim's winding depends on the axes' handedness)
    centre = (lower + upper) / 2.0
    corners = vertices_all[triangles]
    outward = np.einsum("ij,ij->i", np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]),
                        corners.mean(axis=1) - centre)
    triangles[outward < 0] = triangles[outward < 0][:, [0, 2, 1]]
    return vertices_all, triangles, np.concatenate(uv)


def bend_plates(part: mujoco.MjSpec, plates: dict[str, int], sag_m: float, length_m: float,
                cells: int = 40) -> None:
    """Replace each plate geom (name → the part axis it is normal to) of the part's spec by its bent mesh."""
    for name, normal in plates.items():
        geom = part.geom(name)
        centre, half = np.array(geom.pos, dtype=float), np.array(geom.size, dtype=float)
        vertices, triangles, uv = _box_surface(centre - half, centre + half, normal, cells)
        vertices = vertices + sag_displacement(vertices, sag_m, length_m)
        mesh = part.add_mesh(name=BENT_PREFIX + name)
        mesh.uservert = vertices.ravel().tolist()
        mesh.userface = triangles.ravel().tolist()
        mesh.usertexcoord = uv.ravel().tolist()
        mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
        geom.type = mujoco.mjtGeom.mjGEOM_MESH
        geom.meshname = mesh.name
        geom.pos = [0.0, 0.0, 0.0]
