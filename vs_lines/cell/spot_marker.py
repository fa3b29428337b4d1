"""The laser spot marker's look: a laser beam's Gaussian brightness profile drawn as concentric emissive discs
facing the camera (:func:`spot_rings`), each smaller one brighter and a hair nearer the camera than the one
below it. :mod:`vs_lines.cell.laser` moves the stack to the laser's hit and turns it to face the camera.

The discs are opaque: on a surface brighter than the faint outer rings the rim looks darker than the surface,
where a real spot only adds light. The measurement does not mind (it weighs redness, R − max(G, B), which the dim
rings still have over a grey plate); translucent discs, which would add, put the measured spot 2.7 px off in
some views and were not adopted.
"""

from __future__ import annotations

import numpy as np

from vs_lines.geometry.vectors import Array

#: The spot marker floats this many of its (outer) radii off the hit, toward the camera (on the hit's view line,
#: so that it is seen whole and its image centred on the hit's).
SPOT_LIFT = 1.5

#: The spot's colour at full brightness (linear RGB, emissive).
SPOT_RGB = (0.6, 0.03, 0.03)
#: Rings of the spot's brightness profile (discs, :func:`spot_rings`).
SPOT_RINGS = 16
#: Each ring's disc is this thick [m], and this much nearer the camera than the ring below it: thin enough to
#: be a disc, far enough apart for the depth test (≈ 1 µm at 0.6 m).
RING_HALF_THICKNESS_M = 1e-5
RING_STEP_M = 4e-5


def spot_rings(radius: float, count: int = SPOT_RINGS) -> tuple[Array, Array]:
    """Radii [m] and brightness levels in (0, 1] of the spot's discs, outermost first: a Gaussian beam
    I(r) = exp(−2 r² / w²) drawn in ``count`` steps, ring j (1..count) at level j / count out to where
    I = (j − ½) / count; its outer ring has radius ``radius``, which sets w."""
    levels = np.arange(1, count + 1) / count
    extent = np.sqrt(-np.log((np.arange(1, count + 1) - 0.5) / count))  # r / (w / √2) at I = (j − ½)/count
    return radius * extent / extent[0], levels


def ring_lifts(radius: float, count: int = SPOT_RINGS) -> Array:
    """How far each ring's disc floats off the laser's hit toward the camera [m], outermost first."""
    return SPOT_LIFT * radius + RING_STEP_M * np.arange(count)


def spot_discs(radius: float, count: int = SPOT_RINGS) -> tuple[Array, Array, Array]:
    """The marker as :func:`vs_lines.control.seam.laser_spot_point` models it: each disc's radius [m], lift off
    the hit [m] and the brightness it adds inside it (its level less the next outer one's), outermost first."""
    radii, levels = spot_rings(radius, count)
    return radii, ring_lifts(radius, count), np.diff(levels, prepend=0.0)
