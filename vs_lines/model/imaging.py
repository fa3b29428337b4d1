"""What the eye-in-hand camera adds to the ideal render: its settings, validated, and the named presets.

A frame is formed in the order light takes (:mod:`vs_lines.plants.cell_imaging` does it):

1. lens distortion, OpenCV's model with ``distortion`` = (k1, k2, p1, p2, k3) (:mod:`vs_lines.geometry.distortion`);
2. defocus: a Gaussian blur of ``blur_sigma_px`` [px];
3. exposure: the irradiance times ``exposure`` (0.6 under-exposed, > 1 saturates), clipped to 255;
4. sensor noise, fresh every frame: shot plus read noise, variance(s) = σ_r² + g·s for a signal s [grey levels],
   with ``noise_sigma`` = σ the noise at mid-grey (s = 128): σ_r² = ``READ_SHARE`` σ² and
   g = (1 − ``READ_SHARE``) σ² / 128 [grey levels]; then quantised to 8 bits;
5. ``jpeg_quality``: a JPEG stream at that quality (0: none);
6. ``latency_cycles``: frames arrive that many control cycles after they were taken.

Presets (any key overrides its preset's value):

==========  =====  ========  ====  ===============  ====  =======
preset      σ      exposure  blur  distortion       JPEG  latency
==========  =====  ========  ====  ===============  ====  =======
ideal       0      1         0     none             off   0
industrial  2      1         0.7   k1 = −0.1        off   1
harsh       5      0.6       1.5   k1 = −0.25,      70    2
                                   k2 = 0.08
==========  =====  ========  ====  ===============  ====  =======

*industrial* is a good 8-bit machine-vision camera (GigE, uncompressed, a lens of a few percent barrel
distortion, focused a little off the working distance, one frame in flight); *harsh* a cheap or badly set one:
under-exposed and so noisier relative to its signal, out of focus, a short wide lens (k2 > 0 keeps its barrel
one-to-one out to the corners of a 60° image, as real lenses do), a JPEG stream two frames late.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from vs_lines.errors import ScenarioError
from vs_lines.geometry.distortion import NO_DISTORTION, folds, is_distorted
from vs_lines.geometry.vectors import Array
from vs_lines.validation import Spec, check_fields, invalid

#: Share of the noise variance at mid-grey that is read noise (the rest is shot noise, ∝ signal).
READ_SHARE = 0.25
#: Grey level at which ``noise_sigma`` is the noise's standard deviation.
MID_GREY = 128.0

PRESET = Spec("choice", "ideal", choices=("ideal", "industrial", "harsh"))
#: The value of every key, its range and unit (defaults: the ideal camera).
FIELDS: dict[str, Spec] = {
    "noise_sigma": Spec("float", 0.0, 0.0, 100.0, unit="grey levels"),
    "exposure": Spec("float", 1.0, 0.0, 10.0, open_low=True),
    "blur_sigma_px": Spec("float", 0.0, 0.0, 10.0, unit="px"),
    "distortion": Spec("vec5", NO_DISTORTION),
    "jpeg_quality": Spec("int", 0, 0, 100),
    "latency_cycles": Spec("int", 0, 0, 50, unit="cycles"),
}
PRESETS: dict[str, dict[str, Any]] = {
    "ideal": {},
    "industrial": {"noise_sigma": 2.0, "blur_sigma_px": 0.7, "distortion": (-0.1, 0.0, 0.0, 0.0, 0.0),
                   "latency_cycles": 1},
    "harsh": {"noise_sigma": 5.0, "exposure": 0.6, "blur_sigma_px": 1.5,
              "distortion": (-0.25, 0.08, 0.0, 0.0, 0.0), "jpeg_quality": 70, "latency_cycles": 2},
}


@dataclass(frozen=True)
class Imaging:
    """The camera's image formation (see the module): its six settings, the preset they started from and the
    seed of the noise (the run's ``--seed``). Invalid values raise :class:`ScenarioError` naming the field."""

    noise_sigma: float = 0.0  #: noise at mid-grey [grey levels]
    exposure: float = 1.0  #: gain on the irradiance
    blur_sigma_px: float = 0.0  #: defocus, σ of a Gaussian [px]
    distortion: tuple[float, ...] = NO_DISTORTION  #: (k1, k2, p1, p2, k3), OpenCV's order
    jpeg_quality: int = 0  #: 0: no compression
    latency_cycles: int = 0  #: frames arrive this many control cycles late
    seed: int = 0
    preset: str = "ideal"

    def __post_init__(self) -> None:
        check_fields(self, FIELDS, ScenarioError)
        object.__setattr__(self, "distortion", tuple(np.asarray(self.distortion, dtype=float).tolist()))
        PRESET.check(self.preset, "preset", ScenarioError)

    @classmethod
    def from_preset(cls, preset: str = "ideal", seed: int = 0, **overrides: Any) -> Imaging:
        """The ``preset``'s camera with ``overrides`` (keys of :data:`FIELDS`; None: the preset's value)."""
        PRESET.check(preset, "preset", ScenarioError)
        given = {key: value for key, value in overrides.items() if value is not None}
        return cls(**{**PRESETS[preset], **given}, seed=seed, preset=preset)

    @property
    def distorted(self) -> bool:
        """Whether the lens distorts (any coefficient non-zero)."""
        return is_distorted(self.distortion)

    def check_lens(self, K: Array, width: int, height: int) -> None:
        """ScenarioError (field ``distortion``) when the distortion folds over inside the image of a camera with
        intrinsics K (3, 3) [px]."""
        radius = folds(self.distortion, K, width, height)
        if radius is not None:
            exc = invalid(ScenarioError, "distortion", list(self.distortion),
                          f"one-to-one over the {width}×{height} image; it folds over {radius:.0f} px from the "
                          "centre (a barrel k1 < 0 needs a positive k2, or a smaller |k1|)")
            raise exc

    def as_dict(self) -> dict[str, Any]:
        """For the summary JSON (without the seed, which the summary has)."""
        values = dataclasses.asdict(self)
        values.pop("seed")
        values["distortion"] = list(self.distortion)
        return values
