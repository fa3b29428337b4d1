"""What surrounds the trihedron in the welding cell, as a plain value: the ``[scene]`` section of a scenario.

Two presets, and keys that change one thing each on top of the preset:

=================  ======  ======  ============================================================================
key                clean   shop    meaning
=================  ======  ======  ============================================================================
plate_thickness    0.006   0.012   [m] thickness of the three plates (their cut edges show it)
texture_contrast   0       0.05    relative brightness spread of the plates' procedural primer and mill-scale
                                   texture (0: flat paint)
tack_welds         0       3       tack welds along each seam
marker_lines       0       3       chalk and paint-marker lines on each plate (distractor edges)
torch              false   true    welding torch on the flange, camera and laser clamped on it; its tip is the
                                   tool point (TCP)
table              false   true    a slotted fixture table under the part (else a plain fixture block)
lamps              false   true    work lamps over the cell (else the clean cell's two lights)
clutter            false   true    a second part, flat bars and gas bottles next to the part, partly in view
hall               false   true    a concrete floor with walkway lines and the hall's walls (else the grid)
seed               0       0       seed of the textures and the marker lines (the scene is deterministic)
=================  ======  ======  ============================================================================

``clean`` is the ideal cell the quick start uses. Numpy only: the scenario files validate it without MuJoCo;
:mod:`vs_lines.cell.shop` builds it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from vs_lines.errors import ScenarioError
from vs_lines.validation import Spec, check_fields

PRESETS = ("clean", "shop")
#: Every key of ``[scene]`` but ``preset``: its range, and the clean preset's value as the default.
SCENE = {
    "plate_thickness": Spec("float", 0.006, 0.001, 0.05, unit="m"),
    "texture_contrast": Spec("float", 0.0, 0.0, 0.3),
    "tack_welds": Spec("int", 0, 0, 8),
    "marker_lines": Spec("int", 0, 0, 6),
    "torch": Spec("bool", False),
    "table": Spec("bool", False),
    "lamps": Spec("bool", False),
    "clutter": Spec("bool", False),
    "hall": Spec("bool", False),
    "seed": Spec("int", 0, 0, 2**31 - 1),
}
PRESET = Spec("choice", "clean", choices=PRESETS)
#: One line per key (the scenario schema's documentation, which adds each preset's value); absent from a file, a
#: key follows the preset.
SCENE_DOCS = {
    "plate_thickness": "thickness of the three plates (their cut edges show it)",
    "texture_contrast": "relative brightness spread of the plates' procedural primer / mill-scale texture (0: flat "
                        "paint)",
    "tack_welds": "tack welds along each seam",
    "marker_lines": "chalk and paint-marker lines on each plate (distractor edges)",
    "torch": "welding torch on the flange with the camera and laser on it; its tip is the TCP",
    "table": "slotted fixture table under the part (else a plain fixture block)",
    "lamps": "work lamps over the cell (else a key and a fill light)",
    "clutter": "a second part, flat bars, gas bottles and a power source beside the part, partly in view",
    "hall": "concrete floor with walkway lines and the hall's walls (else a grid floor)",
    "seed": "seed of the textures and the marker lines (the scene is deterministic)",
}
#: What the shop preset changes from the clean one.
SHOP = {"plate_thickness": 0.012, "texture_contrast": 0.05, "tack_welds": 3, "marker_lines": 3, "torch": True,
        "table": True, "lamps": True, "clutter": True, "hall": True}
PRESET_VALUES: dict[str, dict[str, Any]] = {
    "clean": {name: spec.default for name, spec in SCENE.items()},
    "shop": {**{name: spec.default for name, spec in SCENE.items()}, **SHOP},
}


@dataclass(frozen=True)
class SceneConfig:
    """The scene around the part (see the module's table); build one with :func:`scene_preset`."""

    preset: str = "clean"
    plate_thickness: float = 0.006  #: [m]
    texture_contrast: float = 0.0
    tack_welds: int = 0  #: per seam
    marker_lines: int = 0  #: per plate
    torch: bool = False
    table: bool = False
    lamps: bool = False
    clutter: bool = False
    hall: bool = False
    seed: int = 0

    def __post_init__(self) -> None:
        check_fields(self, {"preset": PRESET, **SCENE}, ScenarioError)


def scene_preset(preset: str = "clean", **overrides: Any) -> SceneConfig:
    """The ``preset``'s scene with ``overrides`` (keys of :data:`SCENE`; None keeps the preset's value)."""
    PRESET.check(preset, "preset", ScenarioError)
    unknown = sorted(set(overrides) - set(SCENE))
    if unknown:
        raise ScenarioError(f"unknown scene key(s) {', '.join(unknown)}; valid keys: {', '.join(SCENE)}")
    values = {**PRESET_VALUES[preset], **{k: v for k, v in overrides.items() if v is not None}}
    return SceneConfig(preset=preset, **values)

