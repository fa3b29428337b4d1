"""The calibration target: a chessboard drawn as a texture on a thin slab in the cell (``vs-lines calibrate``).

Board frame: origin at the outer corner of the checkered area, x along its ``columns`` squares, y along its
``rows``, z out of the printed face [m]. The inner corners, the points a chessboard detector finds, are at
((i + 1) s, (j + 1) s, 0) for i < columns − 1, j < rows − 1 (s = ``square_m``), listed row by row
(:meth:`Board.corners`). The squares are surrounded by a white margin of ``margin_squares`` squares, which
the detector needs. The texture is mapped onto the slab's face by explicit texture coordinates, so the corners
are exactly where this module says; the slab is ``THICKNESS`` thick, more than the laser spot marker floats off
the floor, and in the laser spot's geom group (2), rendered but seen by neither the laser ray nor the self-occlusion
rays: the spot stays on the floor below it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from vs_lines.cell.errors import CellError
from vs_lines.cell.textures import add_textured_material
from vs_lines.geometry import make_pose, so3_exp
from vs_lines.geometry.vectors import Array
from vs_lines.validation import Spec, check_fields

#: Thickness of the board's slab [m] (more than the laser spot marker's lift off a surface, 1.5 outer radii).
THICKNESS = 0.025
#: Geom group of the board: rendered, and not 0, so the laser ray passes it.
BOARD_GROUP = 2
#: Texels per square of the board's texture (finer than the image's pixels at calibration distances).
TEXELS_PER_SQUARE = 64

_FIELDS = {
    "columns": Spec("int", 9, 3, 40), "rows": Spec("int", 7, 3, 40),
    "square_m": Spec("float", 0.03, 0.0, 0.5, open_low=True, unit="m"),
    "margin_squares": Spec("float", 1.0, 0.5, 5.0),
    "position": Spec("vec3", unit="m"), "rotation_vector": Spec("vec3", unit="rad"),
}


@dataclass(frozen=True)
class Board:
    """A chessboard of ``columns`` × ``rows`` squares of side ``square_m`` [m] with a white margin, at
    ``position`` [m] and ``rotation_vector`` [rad] (its frame in the world; the default lies flat on the floor
    in front of the arm, printed face up, clear of the part)."""

    columns: int = 9
    rows: int = 7
    square_m: float = 0.03
    margin_squares: float = 1.0
    position: Array = field(default_factory=lambda: np.array([0.3, -0.45, THICKNESS]))
    rotation_vector: Array = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        check_fields(self, _FIELDS, CellError)
        if self.columns == self.rows:
            raise CellError(f"columns = rows = {self.columns}: a square board's corners can be listed in two "
                            "orders; give it one more column")

    @property
    def inner(self) -> tuple[int, int]:
        """(corners per row, rows of corners): the pattern size a detector is given."""
        return self.columns - 1, self.rows - 1

    @property
    def size_m(self) -> tuple[float, float]:
        """(width, height) of the whole board, margin included [m]."""
        border = 2.0 * self.margin_squares * self.square_m
        return self.columns * self.square_m + border, self.rows * self.square_m + border

    @property
    def T_world_board(self) -> Array:
        """(4, 4) pose of the board frame in the world."""
        return make_pose(so3_exp(self.rotation_vector), self.position)

    @property
    def centre(self) -> Array:
        """(3,) the checkered area's centre in the board frame [m]."""
        return np.array([self.columns * self.square_m / 2, self.rows * self.square_m / 2, 0.0])

    def corners(self) -> Array:
        """(N, 3) the inner corners in the board frame [m], row by row (x fastest)."""
        nx, ny = self.inner
        i, j = np.meshgrid(np.arange(1, nx + 1), np.arange(1, ny + 1))
        return np.stack([i.ravel() * self.square_m, j.ravel() * self.square_m, np.zeros(i.size)], axis=1)


def board_image(board: Board, texels: int = TEXELS_PER_SQUARE) -> np.ndarray:
    """The printed face (H, W, 3) uint8: black and white squares (black at the board origin's square) inside
    the white margin; row 0 is the board's y = height edge (the texture's top)."""
    margin = round(board.margin_squares * texels)
    width, height = board.columns * texels + 2 * margin, board.rows * texels + 2 * margin
    image = np.full((height, width, 3), 255, np.uint8)
    for j in range(board.rows):
        for i in range(board.columns):
            if (i + j) % 2 == 0:
                top = height - margin - (j + 1) * texels  # y grows upwards on the board, downwards in the image
                image[top:top + texels, margin + i * texels:margin + (i + 1) * texels] = 0
    return image


def add_board(spec: mujoco.MjSpec, frame: mujoco.MjsFrame, board: Board, name: str = "board") -> None:
    """Add ``board`` to ``spec`` in ``frame`` (the board frame's pose in the world): a slab mesh whose face
    carries the board's texture, lit by itself (emission) so that its grey levels do not depend on the cell's
    lights."""
    image = board_image(board)
    material = add_textured_material(spec, name, image, emission=0.8)
    margin = board.margin_squares * board.square_m
    width, height = board.size_m
    x0, y0 = -margin, -margin
    face = [[x0, y0, 0.0], [x0 + width, y0, 0.0], [x0 + width, y0 + height, 0.0], [x0, y0 + height, 0.0]]
    back = [[x, y, -THICKNESS] for x, y, _ in face]
    faces = [0, 1, 2, 0, 2, 3, 4, 6, 5, 4, 7, 6, 0, 4, 5, 0, 5, 1, 1, 5, 6, 1, 6, 2, 2, 6, 7, 2, 7, 3, 3, 7, 4,
             3, 4, 0]
    texcoords = [0, 1, 1, 1, 1, 0, 0, 0] * 2  # the image's row 0 (texture v = 0) along the board's far edge
    spec.add_mesh(name=name, uservert=np.ravel(face + back).tolist(), userface=faces, usertexcoord=texcoords)
    frame.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=name, material=material, group=BOARD_GROUP,
                   contype=0, conaffinity=0)

