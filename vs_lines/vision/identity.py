"""Which detected ray is which trihedron edge (x, y, z), from the shades of the three plates between them.

Seen from inside the octant the image is never mirrored: going around the junction in decreasing image angle
atan2(y, x) (y down), the edges come in the cyclic order x → y → z. Only the starting edge is unknown, and the
plates tell it: plate k (orthogonal to part axis k) lies between edges k+1 and k+2 (indices modulo 3). Shades
are compared after dividing by their mean brightness, so a global illumination change does not matter.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vs_lines.geometry.vectors import Array
from vs_lines.vision.config import VisionError

_DISTANCES = np.array([14.0, 20.0, 26.0, 32.0, 38.0])  # along each sector's bisector from the junction [px]


@dataclass(frozen=True)
class PlateShades:
    """Mean RGB colours (3, 3) [grey levels] of the plates orthogonal to part axes x, y, z (plate k lies
    between edges k+1 and k+2), as seen at the taught pose.

    Attributes:
        rgb: (3, 3) one row per plate.
        max_mismatch: largest accepted mismatch of :func:`identify` (mean distance of the two best-matching
            sectors' normalised shades, a fraction of the mean brightness).
    """

    rgb: Array
    max_mismatch: float = 0.3

    def __post_init__(self) -> None:
        rgb = np.asarray(self.rgb, dtype=float)
        if rgb.shape != (3, 3) or not np.all(np.isfinite(rgb)) or rgb.sum() <= 0:
            raise VisionError(f"PlateShades.rgb must be a finite (3, 3) array of RGB rows, got {rgb!r}")
        object.__setattr__(self, "rgb", rgb)


#: The cell's plates at the default desired view (cream floor plate xy, mid-grey zx, dark yz).
DEFAULT_SHADES = PlateShades(np.array([[32.0, 37.0, 43.0], [82.0, 95.0, 113.0], [242.0, 236.0, 219.0]]))


class Identity(NamedTuple):
    """Rays (in decreasing image angle) → edges: ray j is edge (j + shift) % 3; ``mismatch`` of the shades."""

    shift: int
    mismatch: float


def sector_shades(image: np.ndarray, junction: Array, directions: Array, spot: Array | None = None,
                  spot_radius_px: float = 0.0) -> Array:
    """Median RGB (3, 3) along the bisector of each sector between consecutive rays (3, 2) given in decreasing
    image angle: sector j turns from ray j to ray j+1 by decreasing angle, so its bisector is defined even when
    the two rays are nearly opposite (a plate seen almost edge-on). Samples within ``spot_radius_px`` of the
    laser ``spot`` (2,) [px] are left out (a sector with none left keeps them all): the spot is not the plate."""
    height, width = image.shape[:2]
    theta = np.arctan2(directions[:, 1], directions[:, 0])  # (3,)
    middle = theta - 0.5 * np.mod(theta - theta[[1, 2, 0]], 2.0 * np.pi)
    bisectors = np.column_stack([np.cos(middle), np.sin(middle)])  # (3, 2)
    points = np.rint(junction + _DISTANCES[None, :, None] * bisectors[:, None, :]).astype(np.intp)  # (3, k, 2)
    x, y = np.clip(points[..., 0], 0, width - 1), np.clip(points[..., 1], 0, height - 1)
    samples = image[y, x].astype(float)  # (3, k, 3)
    if spot is not None and np.all(np.isfinite(spot)) and spot_radius_px > 0.0:
        off = np.hypot(x - spot[0], y - spot[1]) <= spot_radius_px  # (3, k)
        off &= ~off.all(axis=1, keepdims=True)
        samples[off] = np.nan
    return np.nanmedian(samples, axis=1)


def identify(shades: Array, reference: PlateShades) -> Identity:
    """The cyclic shift that best matches sector shades (3, 3) to the reference plates; the mismatch is the
    mean of the two best-matching sectors, so that a plate seen edge-on (a sliver: the view is close to its
    plane) or partly hidden does not prevent the identification (two distinct shades fix the shift)."""
    measured = shades / max(float(np.nanmean(shades)), 1e-9)
    taught = reference.rgb / reference.rgb.mean()
    costs = []
    for shift in range(3):
        plates = [(j + 2 + shift) % 3 for j in range(3)]  # sector j lies between edges j+shift and j+1+shift
        distances = np.sort(np.linalg.norm(measured - taught[plates], axis=1))
        costs.append(float(np.mean(distances[:2])))
    best = int(np.argmin(costs))
    return Identity(best, costs[best] if np.isfinite(costs[best]) else np.inf)


def taught_shades(image: np.ndarray, junction: Array, directions_xyz: Array, max_mismatch: float = 0.3,
                  spot: Array | None = None, spot_radius_px: float = 0.0) -> PlateShades:
    """The plate shades of a taught image whose edge directions (3, 2) are given in x, y, z order (samples on
    the laser ``spot`` left out, :func:`sector_shades`)."""
    sectors = sector_shades(image, junction, directions_xyz, spot, spot_radius_px)  # sector j: plate j+2
    return PlateShades(sectors[[1, 2, 0]], max_mismatch)
