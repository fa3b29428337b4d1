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

from vs_lines.control.activation import ScheduleConfig, activation_weights, initial_schedule, update_schedule
from vs_lines.control.law import PluckerCommand
from vs_lines.control.laws import LawContext, LawSpec
from vs_lines.control.measurement import Measurement
from vs_lines.geometry.features import FeatureErrors, feature_errors
from vs_lines.geometry.orientation import mirrored_view
from vs_lines.geometry.vectors import Array
from vs_lines.servo.accuracy import Accuracy, AccuracyGate, AccuracyMeter, AccuracySetup
from vs_lines.servo.floor import LATCH_FACTOR, Settling, Tolerances
from vs_lines.servo.smoothing import FeatureSmoother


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
        smoothing: α of the exponential filter on every measured feature (:mod:`vs_lines.servo.smoothing`;
            0: the law gets each frame's measurement as it is).
        accuracy: what states each run's accuracy (:mod:`vs_lines.servo.accuracy`) and gates its stop on it;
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


def run_loop(plant: Plant, law: LawSpec, desired: Measurement, settings: LoopSettings,
             on_step: Callable[[LoopStep], None] | None = None,
             progress: Callable[[int, int], None] | None = None) -> LoopResult:
    """Servo the plant's runs towards the ``desired`` (taught) measurement with ``law``."""
    batch = plant.batch
    status = np.full(batch, _RUNNING, dtype=np.int8)
    message = np.full(batch, "", dtype=object)
    steps, lost, lost_total, struggling, unseen_spot = (np.zeros(batch, dtype=int) for _ in range(5))
    max_omega = np.zeros(batch)
    controls = law.controls if settings.use_laser else tuple(c for c in law.controls if c != "laser_px")
    settling = Settling(settings.tolerances, controls, batch, free=bool(law.free))
    schedule = initial_schedule(settings.schedule, (batch,))
    timing: dict[str, list[float]] = {"control": [], "cycle": []}
    watch_spot = "laser_px" in controls  # why a law that controls depth never settles: a spot not seen
    errors = feature_errors(desired.features, desired.features)
    last = errors
    smoother = FeatureSmoother(settings.smoothing) if settings.smoothing > 0.0 else None
    gate = _gate(settings.accuracy, plant, settings.dt) if settings.accuracy is not None else None
    i = 0
    try:
        for i in range(settings.max_steps + 1):
            t0 = time.perf_counter()
            t = i * settings.dt
            m, complete = plant.measure(law.needs)
            raw = m.features
            if smoother is not None:
                m = smoother(m, complete)
            t1 = time.perf_counter()
            errors = feature_errors(m.features, desired.features)
            running = status == _RUNNING
            steps[running] = i
            last = _where(running, errors, last)
            no_spot = complete & ~np.isfinite(m.spot_px).all(-1) if law.needs_spot else np.zeros(batch, bool)
            complete = complete & ~no_spot
            lost = np.where(complete, 0, lost + 1)
            lost_total += running & ~complete
            if watch_spot:
                unseen_spot = np.where(np.isfinite(errors.laser_px), 0, unseen_spot + 1)
            for run in np.flatnonzero(running & (lost > settings.lost_cycles)):
                status[run] = _LOST_FEATURES
                message[run] = (f"laser spot not seen ({law.name} needs it)" if no_spot[run]
                                else plant.why_lost(int(run)))
            ambiguous = complete & (status == _RUNNING) & mirrored_view(m.features.u, desired.features.u)
            _stop(status, ambiguous, _AMBIGUOUS_VIEW)
            message[ambiguous] = AMBIGUOUS
            settled = settling.update(errors, complete) & (status == _RUNNING)  # not one just stopped
            if gate is not None:
                pose = odometry(plant)
                gate.meter.add(raw, complete, pose, running)
                settled, failed, why = gate.judge(settled, settling.at_rest, pose)
                _stop(status, failed, _NOT_ACCURATE)
                message[list(why)] = list(why.values())
            _stop(status, settled, _CONVERGED)
            message[settled & settling.at_rest] = AT_REST
            if i == settings.max_steps:
                short = gate.at_budget(status == _RUNNING, odometry(plant)) if gate is not None else {}
                status[list(short)] = _NOT_ACCURATE
                message[list(short)] = list(short.values())
                _stop(status, status == _RUNNING, _MAX_STEPS)
                message[status == _MAX_STEPS] = f"not converged within {settings.max_steps} steps"
                if watch_spot:
                    blind = (status == _MAX_STEPS) & (unseen_spot > 0)
                    message[blind] = [f"{message[run]}: the laser spot was not seen in the last {unseen_spot[run]} "
                                      "cycles, so the depth along u_l was not controlled"
                                      for run in np.flatnonzero(blind)]
            acting = (status == _RUNNING) & complete
            screw, command = np.zeros((batch, 6)), None
            if acting.any():
                schedule = update_schedule(schedule, settings.schedule, t, errors.orientation, errors.image)
                w_h, w_l = activation_weights(schedule, settings.schedule, t)
                context = settings.context._replace(weights=(w_h, w_l if settings.use_laser else 0.0))
                command = law.command(m, desired, context)
                screw = np.where(acting[:, None], command.screw, 0.0)
                bad = acting & ~np.isfinite(screw).all(-1)
                _stop(status, bad, _DIVERGED)
                message[bad] = f"non-finite screw at step {i}"
                screw = np.where((status == _RUNNING)[:, None], screw, 0.0)
            if gate is not None:
                screw = gate.steer(screw, status == _RUNNING)
            max_omega = np.fmax(max_omega, np.abs(screw[:, 3:]).max(-1))
            t2 = time.perf_counter()
            if on_step is not None:
                on_step(LoopStep(i, t, m, errors, command, screw, _BY_CODE[status]))
                timing.setdefault("record", []).append((time.perf_counter() - t2) * 1e3)
            if not (status == _RUNNING).any():
                break
            scale, reasons = plant.apply(screw, settings.dt)
            struggling = np.where(acting & (scale < settings.min_scale), struggling + 1, 0)
            stuck = (status == _RUNNING) & (struggling >= settings.unreachable_steps)
            _stop(status, stuck, _UNREACHABLE)
            message[stuck] = "; ".join(reasons) or "the arm cannot follow the screw"
            t3 = time.perf_counter()
            timing["control"].append((t2 - t1) * 1e3)
            timing["cycle"].append((t3 - t0) * 1e3)
            if progress is not None:
                progress(i + 1, settings.max_steps)
            if stuck.any() and not (status == _RUNNING).any():
                break
    except KeyboardInterrupt:  # Ctrl-C: the runs still going end as interrupted, with what they reached
        running = status == _RUNNING
        status[running] = _INTERRUPTED
        message[running] = f"interrupted (Ctrl-C) at step {i}"
    medians = {key: float(np.median(values)) if values else 0.0
               for key, values in {**plant.timing, **timing}.items()}
    accuracy = gate.meter.state(odometry(plant)) if gate is not None else None
    return LoopResult(_BY_CODE[status], steps, last, message, lost_total, max_omega, medians, accuracy)


def _gate(setup: AccuracySetup, plant: Plant, dt: float) -> AccuracyGate:
    """The accuracy part of the stop rule for ``plant``'s runs (frames ``plant.latency`` cycles old)."""
    meter = AccuracyMeter(setup.model, setup.reference, setup.basis, setup.laser, plant.batch,
                          int(getattr(plant, "latency", 0)))
    return AccuracyGate(meter, setup.requirement, dt)


def _stop(status: Array, mask: Array, reason: int) -> None:
    status[mask & (status == _RUNNING)] = reason


def _where(mask: Array, new: FeatureErrors, old: FeatureErrors) -> FeatureErrors:
    return FeatureErrors(*(np.where(mask, n, o) for n, o in zip(new, old, strict=True)))
