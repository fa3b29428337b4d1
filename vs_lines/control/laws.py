"""The control laws by name, one interface for all: the paper's law and the classical baselines, and a user's
own law as a plain function.

A law maps the current and the taught :class:`~vs_lines.control.measurement.Measurement` and a
:class:`LawContext` (gains, k, the schedule's weights) to a camera screw (v, ω) [m/s, rad/s], camera frame.
:class:`LawSpec` says what else it needs from the plant, which errors it drives to zero (the loop's stop rule
looks at those only) and what it leaves free.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from vs_lines.control.gains import Gains
from vs_lines.control.law import PluckerCommand, plucker_law
from vs_lines.control.line_ibvs import (
    INTERACTION_AT,
    laser_interaction,
    line_ibvs_control,
    line_laser_ibvs_control,
    stacked_interaction,
    supporting_plane,
)
from vs_lines.control.measurement import NEEDS, Measurement
from vs_lines.control.pbvs import pbvs_control
from vs_lines.control.point_ibvs import point_ibvs_control, stacked_point_interaction
from vs_lines.control.rotation import CENTRING_GATE_DEG, CENTRING_WEIGHT, centred_rotation_control
from vs_lines.errors import ScenarioError
from vs_lines.geometry.screw import camera_screw, paper_screw
from vs_lines.geometry.vectors import Array
from vs_lines.validation import Spec, check_fields

#: The errors a law can drive to zero (fields of :class:`~vs_lines.geometry.features.FeatureErrors`).
ERRORS = ("orientation", "image", "laser_px")


#: Ranges of :class:`BaselineConfig`'s fields.
BASELINE_FIELDS = {"gain": Spec("float", low=0.0, open_low=True, unit="1/s"),
                   "interaction_at": Spec("choice", choices=INTERACTION_AT)}


@dataclass(frozen=True)
class BaselineConfig:
    """Gain λ [1/s] of the baselines, and where the IBVS interaction matrices are taken: at the ``current``,
    the ``desired`` (taught) or the ``mean`` features."""

    gain: float = 1.0
    interaction_at: str = "desired"

    def __post_init__(self) -> None:
        check_fields(self, BASELINE_FIELDS, ScenarioError)


class LawContext(NamedTuple):
    """What a law may use besides the measurements."""

    gains: Gains  #: μ_u, μ_h, μ_l of the paper's law [1/s]
    baseline: BaselineConfig  #: λ and the interaction matrices of the baselines
    k: float  #: the laser constant of eq (51) [px/m], identified when teaching
    weights: tuple[Array | float, Array | float] = (1.0, 1.0)  #: (w_h, w_l) of the activation schedule
    depth_weighted: bool = False  #: eq (47) with the taught line depths instead of eq (49)


#: A law: (current, desired, context) → a :class:`PluckerCommand` or just the camera screw (B, 6).
Law = Callable[[Measurement, Measurement, LawContext], "PluckerCommand | Array"]


@dataclass(frozen=True)
class LawSpec:
    """A named law and what the loop must know of it.

    Attributes:
        name: its name on the command line (``--controller``).
        law: the function.
        controls: the errors it drives to zero (of :data:`ERRORS`); the run has converged when those have
            settled within the noise floor.
        free: what it leaves uncontrolled, in words ("" when it controls all 6 DoF).
        needs: what it asks of the plant besides the line features (of :data:`~vs_lines.control.measurement.NEEDS`).
        needs_spot: it cannot act without the laser spot (a run without it is ``lost_features``).
        description: one line for ``--help`` and the docs.
    """

    name: str
    law: Law
    controls: tuple[str, ...] = ERRORS
    free: str = ""
    needs: frozenset[str] = field(default_factory=frozenset)
    needs_spot: bool = False
    description: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "needs", frozenset(self.needs))
        if not self.controls or set(self.controls) - set(ERRORS):
            raise ScenarioError(f"law {self.name!r}: controls = {self.controls!r}: choose among {', '.join(ERRORS)}")
        if self.needs - set(NEEDS):
            raise ScenarioError(f"law {self.name!r}: needs = {sorted(self.needs)}: choose among {', '.join(NEEDS)}")

    def command(self, current: Measurement, desired: Measurement, context: LawContext) -> PluckerCommand:
        """The law's output as a command; a bare screw is reported as the paper's relative screw (V_h = V, Ω;
        V_l = 0), converted where the two screws meet (:func:`~vs_lines.geometry.screw.paper_screw`)."""
        out = self.law(current, desired, context)
        if isinstance(out, PluckerCommand):
            return out
        screw = np.asarray(out, dtype=float)
        V, Omega = paper_screw(screw)
        return PluckerCommand(screw, Omega, V, np.zeros_like(V))


def _plucker(current: Measurement, desired: Measurement, context: LawContext) -> PluckerCommand:
    """Eqs (43), (49) or (47), (53): the paper's law."""
    depths = desired.line_depth if context.depth_weighted else None
    return plucker_law(current.features, desired.features, context.gains, context.k, context.weights, depths)


def visible_law(kappa: float = CENTRING_WEIGHT, gate_deg: float = CENTRING_GATE_DEG) -> Law:
    """The paper's translation and depth control (eqs 49 or 47, 53) with the gated centring rotation
    (:func:`~vs_lines.control.rotation.centred_rotation_control`, κ₀ = ``kappa``, θ₀ = ``gate_deg`` [deg]):
    it keeps the view on large rotations and is eq (43) to first order at the goal."""

    def plucker_visible(current: Measurement, desired: Measurement, context: LawContext) -> PluckerCommand:
        paper = _plucker(current, desired, context)
        c, d = current.features, desired.features
        Omega = centred_rotation_control(c.u, d.u, c.junction, d.junction, context.gains.mu_u, kappa, gate_deg)
        return PluckerCommand(camera_screw(paper.V_h + paper.V_l, Omega), Omega, paper.V_h, paper.V_l)

    return plucker_visible


def _interaction(at: str, current: Array, desired: Array) -> Array:
    if at == "current":
        return current
    if at == "desired":
        return np.broadcast_to(desired, current.shape)
    return 0.5 * (current + desired)


def _line_ibvs(current: Measurement, desired: Measurement, context: LawContext) -> Array:
    """(ρ, θ) line IBVS, v = −λ L⁺ (s − s*) (Espiau, Chaumette & Rives; ViSP's vpFeatureLine)."""
    c, d = current.features, desired.features
    L = _interaction(context.baseline.interaction_at,
                     stacked_interaction(c.h, supporting_plane(c.u, c.h, current.line_depth)),
                     stacked_interaction(d.h, supporting_plane(d.u, d.h, desired.line_depth)))
    return line_ibvs_control(c.h, d.h, L, context.baseline.gain)


def _line_ibvs_laser(current: Measurement, desired: Measurement, context: LawContext) -> Array:
    """(ρ, θ) line IBVS plus the laser coordinate s as a seventh feature (the fair 6-DoF (ρ, θ) baseline)."""
    c, d = current.features, desired.features

    def interaction(m: Measurement) -> Array:
        f = m.features
        lines = stacked_interaction(f.h, supporting_plane(f.u, f.h, m.line_depth))
        return np.concatenate([lines, laser_interaction(f.junction, context.k)], -2)

    L = _interaction(context.baseline.interaction_at, interaction(current), interaction(desired))
    return line_laser_ibvs_control(c.h, d.h, c.laser, d.laser, L, context.baseline.gain)


def _point_ibvs(current: Measurement, desired: Measurement, context: LawContext) -> Array:
    """Point IBVS, v = −λ L⁺ (s − s*) on normalized image points."""
    L = _interaction(context.baseline.interaction_at,
                     stacked_point_interaction(current.points_xy, current.points_depth),
                     stacked_point_interaction(desired.points_xy, desired.points_depth))
    return point_ibvs_control(current.points_xy, desired.points_xy, L, context.baseline.gain)


def _pbvs(current: Measurement, desired: Measurement, context: LawContext) -> Array:
    """PBVS on (c*t_c, θu) from the estimated pose."""
    return pbvs_control(current.T_camera_part, desired.T_camera_part, context.baseline.gain)


LAWS: dict[str, LawSpec] = {}


def register_law(spec: LawSpec) -> LawSpec:
    """Add ``spec`` to :data:`LAWS` under its name (replacing one of the same name); returns it."""
    LAWS[spec.name] = spec
    return spec


def law_spec(law: str | LawSpec | Law, **spec: object) -> LawSpec:
    """The :class:`LawSpec` of a registered name, a spec itself, or a plain function (wrapped, with ``spec``'s
    keywords: ``controls``, ``free``, ``needs``, ``needs_spot``, ``description``)."""
    if isinstance(law, LawSpec):
        return law
    if callable(law):
        return LawSpec(getattr(law, "__name__", "custom"), law, **spec)  # type: ignore[arg-type]
    if law not in LAWS:
        raise ScenarioError(f"controller = {law!r}: unknown law; choose one of {', '.join(LAWS)}")
    return LAWS[law]


register_law(LawSpec("plucker", _plucker, needs=frozenset(), description=(
    "the paper's law: eq (43) rotation, eq (49) translation, eq (53) depth from the laser")))
register_law(LawSpec("plucker-visible", visible_law(), needs=frozenset(), description=(
    "the paper's translation and depth control, rotation eq (43) plus the junction's view line with a weight that "
    "fades near the goal (keeps the view on large rotations; eq 43's linearisation at the goal)")))
register_law(LawSpec("line-ibvs", _line_ibvs, controls=("orientation", "image"), needs=frozenset({"line_depth"}),
                     free="translation along the junction's view line u_l (three concurrent image lines fix 5 DoF)",
                     description="classical (ρ, θ) line IBVS (ViSP vpFeatureLine), no laser: 5 DoF"))
register_law(LawSpec("line-ibvs-laser", _line_ibvs_laser, needs=frozenset({"line_depth"}),
                     description="(ρ, θ) line IBVS plus the laser coordinate s as a seventh feature: 6 DoF"))
register_law(LawSpec("point-ibvs", _point_ibvs, needs=frozenset({"points"}),
                     description="classical point IBVS on the junction and points along the edges"))
register_law(LawSpec("pbvs", _pbvs, needs=frozenset({"pose"}), needs_spot=True,
                     description="PBVS from the pose estimated from the edges (§4.4) and the calibrated laser"))
