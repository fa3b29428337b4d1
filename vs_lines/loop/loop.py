"""The one control loop, for every plant and every law.

One cycle: the plant measures → the errors against the taught features → the stop rules → the schedule →
the law → the plant applies the camera screw for one control period. The loop owns the schedule, the stop
rules and their statuses, the timings, Ctrl-C and the per-cycle hook; a plant owns everything physical
(rendering and vision, or an ideal camera; the arm, or an exact SE(3) integration) and a law only maps
measurements to a screw. Batched: a plant may run B independent runs at once (the ideal simulator does).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple, Protocol

import numpy as np

from vs_lines.control.activation import (
    ScheduleConfig,
    ScheduleState,
    activation_weights,
    initial_schedule,
    update_schedule,
)
from vs_lines.control.law import PluckerCommand
from vs_lines.control.laws import LawContext, LawSpec
from vs_lines.control.measurement import Measurement
from vs_lines.geometry.features import FeatureErrors, LineFeatures, feature_errors
from vs_lines.geometry.orientation import mirrored_view
from vs_lines.geometry.vectors import Array
from vs_lines.interrupt import raise_pending, signal_name
from vs_lines.loop.accuracy import Accuracy, AccuracyGate, AccuracyMeter, AccuracySetup
from vs_lines.loop.floor import LATCH_FACTOR, Settling, Tolerances
from vs_lines.loop.smoothing import FeatureSmoother


class Status(StrEnum):
    """How a run ended (``running`` while it goes)."""

    RUNNING = "running"
    CONVERGED = "converged"  #: the controlled errors settled within the noise floor
    MAX_STEPS = "max_steps"  #: out of steps
    LOST_FEATURES = "lost_features"  #: a line, the junction (or the spot a law needs) not measured
    DIVERGED = "diverged"  #: a non-finite value
    UNREACHABLE = "unreachable"  #: the arm could not follow the screw
    INTERRUPTED = "interrupted"  #: Ctrl-C
    ACCURACY_NOT_REACHED = "accuracy_not_reached"  #: settled, but the stated bound stays above the requirement
    AMBIGUOUS_VIEW = "ambiguous_view"  #: §4.4 cannot tell a convex from a concave corner (the mirrored reading)


#: The loop keeps each run's status as a small integer (an index into ``_BY_CODE``): comparing enum members in
#: object arrays costs more than the rest of a kinematic cycle's bookkeeping. Hooks and results get Status.
_BY_CODE = np.array(list(Status), dtype=object)
(_RUNNING, _CONVERGED, _MAX_STEPS, _LOST_FEATURES, _DIVERGED, _UNREACHABLE, _INTERRUPTED, _NOT_ACCURATE,
 _AMBIGUOUS_VIEW) = range(len(_BY_CODE))
#: The message of a run that converged by coming to rest above the taught floor (:class:`Settling`).
AT_REST = (f"came to rest within {LATCH_FACTOR:g} noise floors, above the taught floor (the view differs from the "
           "taught one)")

#: The message of a run stopped on the ambiguous view of §4.4 (:func:`~vs_lines.geometry.orientation.mirrored_view`).
AMBIGUOUS = ("§4.4: the edges read from this image are the mirror image of the taught ones: the corner is seen "
             "from the other side of its plates (convex, not concave), where one image fits both")

#: Every status a finished run can have, in the summary's wording.
STATUSES = tuple(s.value for s in Status if s is not Status.RUNNING)


class Plant(Protocol):
    """What the loop drives. Ground truth may be used in ``why_lost``'s message only, never for control."""

    batch: int  #: B, the number of runs
    timing: dict[str, list[float]]  #: the plant's own stages [ms], one entry per cycle

    def measure(self, needs: frozenset[str]) -> tuple[Measurement, Array]:
        """This cycle's measurement (with the optional fields ``needs`` names) and (B,) which runs saw the
        lines and the junction."""
        ...

    def apply(self, screw: Array, dt: float) -> tuple[Array, tuple[str, ...]]:
        """Move by the camera screws (B, 6) for ``dt`` [s]; (B,) the share of each screw followed (1: all) and
        why not, in words."""
        ...

    def why_lost(self, run: int) -> str:
        """What run ``run`` does not see, in words."""
        ...


def odometry(plant: Plant) -> Array:
    """(B, 4, 4) the cameras' poses as the robot itself knows them (its encoders and kinematics, or an ideal
    camera's commands), in a fixed frame: a plant's ``odometry()``, identities for a plant without one."""
    known = getattr(plant, "odometry", None)
    return known() if known is not None else np.broadcast_to(np.eye(4), (plant.batch, 4, 4))


@dataclass(frozen=True)
class LoopSettings:
    """What the loop needs besides the plant and the law.

    Attributes:
        context: gains, k and the baselines' settings (the schedule's weights are filled in each cycle).
        schedule: the activation schedule, latches already from the noise floor.
        tolerances: the stop rule, already from the noise floor.
        dt: control period [s]; max_steps: the step budget.
        use_laser: depth control from the laser (off: V_l = 0 and |s − s*| is not a stop criterion).
        lost_cycles: cycles a lost feature is waited for (screw zero) before the run stops.
        min_scale, unreachable_steps: a plant that follows less than ``min_scale`` of the screw for that many
            cycles is unreachable.
        smoothing: α of the exponential filter on every measured feature (:mod:`vs_lines.loop.smoothing`;
            0: the law gets each frame's measurement as it is).
        accuracy: what states each run's accuracy (:mod:`vs_lines.loop.accuracy`) and gates its stop on it;
            None: no bound.
    """

    context: LawContext
    schedule: ScheduleConfig
    tolerances: Tolerances
    dt: float = 0.02
    max_steps: int = 5000
    use_laser: bool = True
    lost_cycles: int = 0
    min_scale: float = 0.05
    unreachable_steps: int = 25
    smoothing: float = 0.0
    accuracy: AccuracySetup | None = None


class LoopStep(NamedTuple):
    """One cycle, as the per-cycle hook sees it."""

    cycle: int  #: the loop's cycle, from 0
    time: float  #: [s]
    measurement: Measurement
    errors: FeatureErrors
    command: PluckerCommand | None  #: None on a cycle without a command (lost, stopped)
    screw: Array  #: (B, 6) what was applied [m/s, rad/s]
    status: Array  #: (B,) Status of each run after this cycle's stop rules


class LoopResult(NamedTuple):
    """Per run (B): how it ended, at which step, its last measured errors, why; and the loop's counts."""

    status: Array  #: (B,) of Status (never running)
    steps: Array  #: (B,) control steps applied before the stop
    errors: FeatureErrors  #: each (B,): the last measured errors
    message: Array  #: (B,) str, "" when converged
    lost_cycles: Array  #: (B,) cycles without a complete measurement
    max_abs_omega: Array  #: (B,) largest |ω| commanded [rad/s]
    timing_ms: dict[str, float]  #: medians per cycle [ms]: the plant's stages, control, the hook ("record", when
    #: one is given) and the whole cycle (all of them)
    accuracy: Accuracy | None = None  #: each run's stated accuracy at its stop (None without a setup)


class _Runs:
    """Each run's bookkeeping (B,): its status code, why it stopped, its counters."""

    def __init__(self, batch: int) -> None:
        self.status = np.full(batch, _RUNNING, dtype=np.int8)
        self.message = np.full(batch, "", dtype=object)
        self.steps, self.lost, self.lost_total, self.struggling, self.unseen_spot = (
            np.zeros(batch, dtype=int) for _ in range(5))
        self.max_omega = np.zeros(batch)

    @property
    def running(self) -> Array:
        """(B,) the runs still going."""
        return self.status == _RUNNING

    def stop(self, mask: Array, reason: int, why: str | None = None) -> None:
        """Stop the running runs of ``mask`` with ``reason`` (and ``why``, in words)."""
        stopping = mask & self.running
        if why is not None:
            self.message[stopping] = why
        self.status[stopping] = reason


class _Cycle(NamedTuple):
    """What one cycle measured: the (smoothed) measurement, the raw features, the errors and which runs saw
    every feature the law needs."""

    measurement: Measurement
    raw: LineFeatures
    errors: FeatureErrors
    complete: Array


def run_loop(plant: Plant, law: LawSpec, desired: Measurement, settings: LoopSettings,
             on_step: Callable[[LoopStep], None] | None = None,
             progress: Callable[[int, int], None] | None = None) -> LoopResult:
    """Servo the plant's runs towards the ``desired`` (taught) measurement with ``law``."""
    batch = plant.batch
    runs = _Runs(batch)
    controls = law.controls if settings.use_laser else tuple(c for c in law.controls if c != "laser_px")
    rules = _StopRules(Settling(settings.tolerances, controls, batch, free=bool(law.free)),
                       _gate(settings.accuracy, plant, settings.dt) if settings.accuracy is not None else None,
                       "laser_px" in controls,  # a law that controls depth never settles without the spot
                       desired.features.u)
    schedule = initial_schedule(settings.schedule, (batch,))
    timing: dict[str, list[float]] = {"control": [], "cycle": []}
    last = feature_errors(desired.features, desired.features)
    smoother = FeatureSmoother(settings.smoothing) if settings.smoothing > 0.0 else None
    i = 0
    try:
        for i in range(settings.max_steps + 1):
            raise_pending()  # a signal whose exception a finaliser dropped ends the loop here
            t0 = time.perf_counter()
            cycle = _measure(plant, law, desired, smoother)
            t1 = time.perf_counter()
            running = runs.running
            runs.steps[running] = i
            last = _where(running, cycle.errors, last)
            complete = rules.judge(runs, plant, law, settings, cycle, i)
            schedule, command, screw, acting = _command(runs, law, desired, settings, schedule, cycle, complete,
                                                        i * settings.dt, i)
            if rules.gate is not None:
                screw = rules.gate.steer(screw, runs.running)
            runs.max_omega = np.fmax(runs.max_omega, np.abs(screw[:, 3:]).max(-1))
            t2 = time.perf_counter()
            if on_step is not None:
                on_step(LoopStep(i, i * settings.dt, cycle.measurement, cycle.errors, command, screw,
                                 _BY_CODE[runs.status]))
                timing.setdefault("record", []).append((time.perf_counter() - t2) * 1e3)
            if not runs.running.any():
                break
            stuck = _apply(runs, plant, settings, screw, acting)
            timing["control"].append((t2 - t1) * 1e3)
            timing["cycle"].append((time.perf_counter() - t0) * 1e3)
            if progress is not None:
                progress(i + 1, settings.max_steps)
            if stuck.any() and not runs.running.any():
                break
    except KeyboardInterrupt:  # Ctrl-C: the runs still going end as interrupted, with what they reached
        # the step the summary reports (the last one measured: cycle i may have been cut before its measurement)
        reached = int(runs.steps[runs.running].max(initial=0))
        runs.stop(runs.running, _INTERRUPTED, f"interrupted ({signal_name()}) at step {reached}")
    medians = {key: float(np.median(values)) if values else 0.0
               for key, values in {**plant.timing, **timing}.items()}
    accuracy = rules.gate.meter.state(odometry(plant)) if rules.gate is not None else None
    return LoopResult(_BY_CODE[runs.status], runs.steps, last, runs.message, runs.lost_total, runs.max_omega,
                      medians, accuracy)


def _measure(plant: Plant, law: LawSpec, desired: Measurement, smoother: FeatureSmoother | None) -> _Cycle:
    """The plant's measurement (filtered where a smoother is given), its errors against the taught one."""
    m, complete = plant.measure(law.needs)
    raw = m.features
    if smoother is not None:
        m = smoother(m, complete)
    return _Cycle(m, raw, feature_errors(m.features, desired.features), complete)


@dataclass
class _StopRules:
    """The stop rules but the arm's: lost features, the ambiguous view, settling (with the accuracy gate) and
    the step budget."""

    settling: Settling
    gate: AccuracyGate | None
    watch_spot: bool  #: the law controls depth: say so when the spot was not seen at the budget
    desired_u: Array  #: the taught edge directions (the ambiguous view is their mirror image)

    def judge(self, runs: _Runs, plant: Plant, law: LawSpec, settings: LoopSettings, cycle: _Cycle,
              i: int) -> Array:
        """Apply the rules to this cycle; returns (B,) the runs whose measurement is complete."""
        m, errors = cycle.measurement, cycle.errors
        running = runs.running
        no_spot = (cycle.complete & ~np.isfinite(m.spot_px).all(-1) if law.needs_spot
                   else np.zeros(len(running), bool))
        complete = cycle.complete & ~no_spot
        runs.lost = np.where(complete, 0, runs.lost + 1)
        runs.lost_total += running & ~complete
        if self.watch_spot:
            runs.unseen_spot = np.where(np.isfinite(errors.laser_px), 0, runs.unseen_spot + 1)
        for run in np.flatnonzero(running & (runs.lost > settings.lost_cycles)):
            runs.status[run] = _LOST_FEATURES
            runs.message[run] = (f"laser spot not seen ({law.name} needs it)" if no_spot[run]
                                 else plant.why_lost(int(run)))
        ambiguous = complete & runs.running & mirrored_view(m.features.u, self.desired_u)
        runs.stop(ambiguous, _AMBIGUOUS_VIEW, AMBIGUOUS)
        settled = self.settling.update(errors, complete) & runs.running  # not one just stopped
        if self.gate is not None:
            pose = odometry(plant)
            self.gate.meter.add(cycle.raw, complete, pose, running)
            settled, failed, why = self.gate.judge(settled, self.settling.at_rest, pose)
            runs.stop(failed, _NOT_ACCURATE)
            runs.message[list(why)] = list(why.values())
        runs.stop(settled, _CONVERGED)
        runs.message[settled & self.settling.at_rest] = AT_REST
        if i == settings.max_steps:
            self._at_budget(runs, plant, settings)
        return complete

    def _at_budget(self, runs: _Runs, plant: Plant, settings: LoopSettings) -> None:
        """The last step: a run the accuracy gate holds is accuracy_not_reached, the others max_steps (and
        whether the spot was missing, for a law that controls depth)."""
        short = self.gate.at_budget(runs.running, odometry(plant)) if self.gate is not None else {}
        runs.status[list(short)] = _NOT_ACCURATE
        runs.message[list(short)] = list(short.values())
        runs.stop(runs.running, _MAX_STEPS, f"not converged within {settings.max_steps} steps")
        if self.watch_spot:
            blind = (runs.status == _MAX_STEPS) & (runs.unseen_spot > 0)
            runs.message[blind] = [f"{runs.message[run]}: the laser spot was not seen in the last "
                                   f"{runs.unseen_spot[run]} cycles, so the depth along u_l was not controlled"
                                   for run in np.flatnonzero(blind)]


def _command(runs: _Runs, law: LawSpec, desired: Measurement, settings: LoopSettings, schedule: ScheduleState,
             cycle: _Cycle, complete: Array, t: float, i: int
             ) -> tuple[ScheduleState, PluckerCommand | None, Array, Array]:
    """The law's screw (B, 6) for the running runs that measured everything (zero for the others), the
    schedule updated; a non-finite screw stops its run as diverged. Returns the schedule, the command (None
    when no run acts), the screw and (B,) the runs that acted."""
    acting = runs.running & complete
    screw, command = np.zeros((len(acting), 6)), None
    if acting.any():
        errors = cycle.errors
        schedule = update_schedule(schedule, settings.schedule, t, errors.orientation, errors.image)
        w_h, w_l = activation_weights(schedule, settings.schedule, t)
        context = settings.context._replace(weights=(w_h, w_l if settings.use_laser else 0.0))
        command = law.command(cycle.measurement, desired, context)
        screw = np.where(acting[:, None], command.screw, 0.0)
        runs.stop(acting & ~np.isfinite(screw).all(-1), _DIVERGED, f"non-finite screw at step {i}")
        screw = np.where(runs.running[:, None], screw, 0.0)
    return schedule, command, screw, acting


def _apply(runs: _Runs, plant: Plant, settings: LoopSettings, screw: Array, acting: Array) -> Array:
    """Move the plant by ``screw``; a run that follows less than ``min_scale`` of it for ``unreachable_steps``
    cycles stops as unreachable. Returns (B,) the runs stopped so."""
    scale, reasons = plant.apply(screw, settings.dt)
    runs.struggling = np.where(acting & (scale < settings.min_scale), runs.struggling + 1, 0)
    stuck = runs.running & (runs.struggling >= settings.unreachable_steps)
    runs.stop(stuck, _UNREACHABLE, "; ".join(reasons) or "the arm cannot follow the screw")
    return stuck


def _gate(setup: AccuracySetup, plant: Plant, dt: float) -> AccuracyGate:
    """The accuracy part of the stop rule for ``plant``'s runs (frames ``plant.latency`` cycles old)."""
    meter = AccuracyMeter(setup.model, setup.reference, setup.basis, setup.laser, plant.batch,
                          int(getattr(plant, "latency", 0)))
    return AccuracyGate(meter, setup.requirement, dt)


def _where(mask: Array, new: FeatureErrors, old: FeatureErrors) -> FeatureErrors:
    return FeatureErrors(*(np.where(mask, n, o) for n, o in zip(new, old, strict=True)))
