"""The one loop: statuses, stop rules from the noise floor, user laws and injected plants."""

from __future__ import annotations

import numpy as np
import pytest

from vs_lines.config.scenario import load_scenario
from vs_lines.control.activation import ScheduleConfig
from vs_lines.control.gains import Gains
from vs_lines.control.laws import LAWS, BaselineConfig, LawContext, law_spec
from vs_lines.control.measurement import Measurement, unmeasured
from vs_lines.geometry.features import FeatureErrors, LineFeatures
from vs_lines.loop.floor import (
    LATCH_FACTOR,
    PLATEAU_WINDOWS,
    TOLERANCE_FACTOR,
    NoiseFloor,
    Settling,
    StopOverrides,
    Tolerances,
    noise_floor,
    schedule_from_floor,
    tolerances_from_floor,
)
from vs_lines.loop.loop import STATUSES, LoopSettings, Status, run_loop
from vs_lines.loop.setups import kinematic_setup
from vs_lines.plants.kinematic_run import simulate
from vs_lines.studies.conditions import apply_condition


def test_every_status_of_the_summary_is_in_the_enum():
    """The statuses the architecture lists, unreachable, accuracy_not_reached and ambiguous_view included, are the
    loop's enum (and only those)."""
    assert set(STATUSES) == {"converged", "max_steps", "lost_features", "diverged", "unreachable", "interrupted",
                             "accuracy_not_reached", "ambiguous_view"}


def test_noise_floor_is_the_95th_percentile_of_the_frame_errors(rng):
    """Frames of unit vectors jittered by σ: the floor is the errors' 95th percentile, the laser's from its
    still frames and the motion residuals together."""
    n, sigma = 400, 1e-3
    h = np.tile(np.eye(3), (n, 1, 1)) + rng.normal(scale=sigma, size=(n, 3, 3))
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    laser = rng.normal(scale=0.05, size=n)
    frames = LineFeatures(h, h, np.tile([0.0, 0.0, 1.0], (n, 1)), laser)
    reference = LineFeatures(np.eye(3), np.eye(3), np.array([0.0, 0.0, 1.0]), np.array(0.0))
    floor = noise_floor(frames, reference, np.zeros(0))
    errors = np.linalg.norm(h - np.eye(3), axis=-1).sum(-1)
    assert floor.orientation == pytest.approx(np.percentile(errors, 95)) == floor.image
    assert floor.laser_px == pytest.approx(np.percentile(np.abs(laser), 95)) and floor.frames == n
    with_motion = noise_floor(frames, reference, np.full(n, 1.0))  # residuals dominate the laser's floor
    assert with_motion.laser_px > 0.5


def test_tolerances_and_latches_follow_the_floor_unless_set():
    """Unset: the floor (never below the plant's resolution; of the filter's output with the features smoothed)
    and latches of at least 5 floors; set: as set."""
    floor = NoiseFloor(0.01, 0.02, 0.3, 20)
    resolution = Tolerances(1e-9, 0.05, 1e-6)
    tol = tolerances_from_floor(floor, resolution, StopOverrides(), 7)
    assert (tol.orientation, tol.image, tol.laser_px, tol.settle_steps) == (0.01, 0.05, 0.3, 7)
    assert tolerances_from_floor(floor, resolution, StopOverrides(laser_px=2.0), 7).laser_px == 2.0
    smoothed = tolerances_from_floor(floor, resolution, StopOverrides(), 7, smoothing=0.1)  # the filter's output
    assert smoothed.laser_px == pytest.approx(0.3 * np.sqrt(0.1 / 1.9)) and smoothed.image == 0.05
    schedule = schedule_from_floor(ScheduleConfig(), floor, StopOverrides())
    assert schedule.translation_threshold == pytest.approx(0.05)
    assert schedule.depth_threshold == pytest.approx(0.15)
    quiet = schedule_from_floor(ScheduleConfig(), NoiseFloor(0, 0, 0, 1), StopOverrides(depth_threshold=0.5))
    assert quiet.translation_threshold == ScheduleConfig().translation_threshold and quiet.depth_threshold == 0.5


def errors_of(values) -> FeatureErrors:
    v = np.atleast_1d(np.asarray(values, dtype=float))
    return FeatureErrors(v, v, v, v, v)


def test_settling_accepts_noise_at_the_floor_and_refuses_a_falling_or_large_error(rng):
    """Errors jittering at the floor settle once the window is full; an error above the floor, or one spike
    beyond 3 floors in the window, does not."""
    tol = Tolerances(1.0, 1.0, 1.0, settle_steps=10)
    noisy = Settling(tol, ("orientation",), 1)
    outcome = [bool(noisy.update(errors_of(rng.uniform(0, 0.95)), np.array([True]))[0]) for _ in range(12)]
    assert outcome[:9] == [False] * 9 and all(outcome[9:])
    high = Settling(tol, ("orientation",), 1)
    assert not any(high.update(errors_of(1.5), np.array([True]))[0] for _ in range(20))
    spiky = Settling(tol, ("orientation",), 1)
    values = [0.1] * 9 + [TOLERANCE_FACTOR * 1.1]
    assert not any(spiky.update(errors_of(v), np.array([True]))[0] for v in values)


def test_a_law_with_a_free_dof_settles_where_its_errors_stop_falling_near_the_floor(rng):
    """At rest away from the taught depth the floor is too strict: errors jittering at 2 floors never settle
    for a 6-DoF law but do for one that leaves a DoF free, once they stop falling; while they still fall,
    or sit beyond LATCH_FACTOR floors, they do not."""
    tol = Tolerances(1.0, 1.0, 1.0, settle_steps=10)
    six, five = Settling(tol, ("orientation",), 1), Settling(tol, ("orientation",), 1, free=True)
    jitter = 2.0 + rng.uniform(-0.3, 0.3, size=60)
    assert not any(six.update(errors_of(v), np.array([True]))[0] for v in jitter)
    outcome = [bool(five.update(errors_of(v), np.array([True]))[0]) for v in jitter]
    assert not any(outcome[:19]) and any(outcome)  # two full windows first
    falling = Settling(tol, ("orientation",), 1, free=True)
    decay = 4.5 * np.exp(-0.05 * np.arange(30)) + 1.1  # from 5.6 to ~2.1 floors, always falling
    assert not any(falling.update(errors_of(v), np.array([True]))[0] for v in decay)
    far = Settling(tol, ("orientation",), 1, free=True)
    assert not any(far.update(errors_of(LATCH_FACTOR * 1.2), np.array([True]))[0] for _ in range(40))


def test_every_law_comes_to_rest_on_a_plateau_above_the_floor_after_plateau_windows(rng):
    """A 6-DoF law whose errors jitter at 2 floors (a view the taught floor does not describe) settles once they
    have stayed within LATCH_FACTOR floors for PLATEAU_WINDOWS windows, flagged at_rest; one excursion beyond
    restarts the count; errors within the floor settle at once and are not at rest."""
    tol = Tolerances(1.0, 1.0, 1.0, settle_steps=10)
    plateau = PLATEAU_WINDOWS * 10
    six = Settling(tol, ("orientation",), 1)
    jitter = 2.0 + rng.uniform(-0.3, 0.3, plateau + 20)
    outcome = [bool(six.update(errors_of(v), np.array([True]))[0]) for v in jitter]
    assert outcome.index(True) == 9 + plateau - 1 and bool(six.at_rest[0])  # counted from the first full window
    broken = Settling(tol, ("orientation",), 1)
    values = [2.0] * (plateau // 2) + [LATCH_FACTOR * TOLERANCE_FACTOR * 1.1] + [2.0] * (plateau + 20)
    outcome = [bool(broken.update(errors_of(v), np.array([True]))[0]) for v in values]
    # counted again once the excursion has left the 10-cycle window: plateau cycles after that
    assert outcome.index(True) == plateau // 2 + 10 + plateau - 1
    within = Settling(tol, ("orientation",), 1)
    assert [bool(within.update(errors_of(0.5), np.array([True]))[0]) for _ in range(10)][-1]
    assert not within.at_rest[0]


class FakePlant:
    """A plant that measures the taught features, loses them at ``lose_at`` and follows ``scale`` of a screw."""

    def __init__(self, desired: Measurement, lose_at: int = 10**9, scale: float = 1.0, interrupt_at: int = -1,
                 spot: bool = True):
        self.batch, self.timing = 1, {"vision": []}
        self.desired, self.lose_at, self.scale, self.interrupt_at = desired, lose_at, scale, interrupt_at
        self.spot = spot
        self.cycles = 0

    def measure(self, needs):
        if self.cycles == self.interrupt_at:
            raise KeyboardInterrupt
        self.cycles += 1
        offset = 0.0 if self.scale == 1.0 else 0.1  # an arm that cannot follow never gets there
        f = self.desired.features
        seen = LineFeatures(f.h, f.u, f.junction, f.laser + offset if self.spot else np.full_like(f.laser, np.nan))
        return self.desired._replace(features=seen), np.array([self.cycles <= self.lose_at])

    def apply(self, screw, dt):
        return np.array([self.scale]), ("joint 3 at its limit",)

    def why_lost(self, run):
        return "edge z hidden"


@pytest.fixture
def taught() -> Measurement:
    f = LineFeatures(np.eye(3)[None], np.eye(3)[None], np.array([[0.0, 0.0, 1.0]]), np.array([0.0]))
    return Measurement(f, np.zeros((1, 2)), **unmeasured(1, 3, 4))


def loop_settings(max_steps: int = 100) -> LoopSettings:
    return LoopSettings(LawContext(Gains(), BaselineConfig(), k=100.0), ScheduleConfig(),
                        Tolerances(1e-6, 1e-6, 1e-3, settle_steps=5), max_steps=max_steps)


def test_loop_statuses_from_injected_plants(taught):
    """The loop alone, on fake plants: converged after the settle window, lost with the plant's reason,
    unreachable with the arm's, interrupted by Ctrl-C, max_steps when the budget runs out."""
    paper = LAWS["plucker"]
    converged = run_loop(FakePlant(taught), paper, taught, loop_settings())
    assert converged.status[0] == Status.CONVERGED and converged.steps[0] == 4
    lost = run_loop(FakePlant(taught, lose_at=2), paper, taught, loop_settings())
    assert lost.status[0] == Status.LOST_FEATURES and lost.message[0] == "edge z hidden" and lost.steps[0] == 2
    stuck = run_loop(FakePlant(taught, scale=0.0), paper, taught, loop_settings())
    assert stuck.status[0] == Status.UNREACHABLE and "joint 3" in stuck.message[0] and stuck.steps[0] == 24
    interrupted = run_loop(FakePlant(taught, interrupt_at=3), paper, taught, loop_settings())
    assert interrupted.status[0] == Status.INTERRUPTED and "Ctrl-C" in interrupted.message[0]
    budget = run_loop(FakePlant(taught, scale=0.5), paper, taught, loop_settings(max_steps=7))
    assert budget.status[0] == Status.MAX_STEPS and budget.steps[0] == 7
    assert budget.message[0] == "not converged within 7 steps"
    blind = run_loop(FakePlant(taught, spot=False), paper, taught, loop_settings(max_steps=30))
    assert blind.status[0] == Status.MAX_STEPS and "laser spot was not seen in the last 31 cycles" in blind.message[0]


def test_a_users_law_as_a_plain_function_runs_in_the_loop():
    """A plain function (here: PBVS with twice the gain) is a law; it servoes the kinematic plant to the pose."""
    pbvs = LAWS["pbvs"]

    def fast_pbvs(current, desired, context):
        return 2.0 * pbvs.command(current, desired, context).screw

    spec = law_spec(fast_pbvs, needs={"pose"}, needs_spot=True, description="PBVS, λ doubled")
    scenario = load_scenario("complex")
    setup = kinematic_setup(scenario, controller=spec)
    result = simulate(setup, scenario.desired_pose(), scenario.initial_pose(), keep_history=False)
    reference = simulate(kinematic_setup(scenario, controller="pbvs"), scenario.desired_pose(),
                         scenario.initial_pose(), keep_history=False)
    assert result.status[0] == "converged" and result.translation_error_m[0] < 1e-6
    assert result.steps[0] < 0.7 * reference.steps[0]  # twice the gain: about half the time


@pytest.mark.parametrize("condition", ["noise-0.3px", "noise-1px"])
def test_noise_conditions_converge_with_the_default_thresholds(condition):
    """Under pixel noise the floor measured when teaching sets the tolerances and latches: every run of a
    small batch converges (the depth latch opens), and the floor grows with the noise."""
    scenario = load_scenario("complex")
    setup = apply_condition(kinematic_setup(scenario), condition, seed=3)
    starts = np.stack([scenario.initial_pose()] * 4)
    result = simulate(setup, scenario.desired_pose(), starts, keep_history=False)
    assert np.all(result.status == "converged"), result.message
    assert result.floor.orientation > 1e-4 and result.schedule.depth_threshold > 1e-3
    assert np.all(result.translation_error_m < 0.03)
