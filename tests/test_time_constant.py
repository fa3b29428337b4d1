"""[control] time_constant: every law gets the same nominal time constant τ (fair comparisons), derived from the
linearised laws at the taught pose (control/gains.py), and measured here in the ideal-camera simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vs_lines.config.scenario import scenario_from_dict
from vs_lines.control.gains import time_constant_gains
from vs_lines.errors import ScenarioError
from vs_lines.geometry import inverse, so3_log
from vs_lines.loop.run import run_scenario
from vs_lines.loop.setups import kinematic_setup

OFFSETS = {  # a small initial error on one DoF: translation [m], rotation vector [rad], in the taught frame
    "rotation about x": ([0.0, 0.0, 0.0], [0.05, 0.0, 0.0]),
    "rotation about z": ([0.0, 0.0, 0.0], [0.0, 0.0, 0.05]),
    "lateral x": ([0.01, 0.0, 0.0], [0.0, 0.0, 0.0]),
    "lateral y": ([0.0, 0.01, 0.0], [0.0, 0.0, 0.0]),
    "depth": ([0.0, 0.0, 0.01], [0.0, 0.0, 0.0]),
}


def e_folding_time(tau: float, offset: str, controller: str, view: list[float] | None = None) -> float:
    """Seconds until the pose error on ``offset``'s DoF has fallen to 1/e of its start."""
    translation, rotation = OFFSETS[offset]
    scenario = scenario_from_dict({
        "desired": {"distance": 0.6, "view_direction": view or [-1.0, -1.0, -1.0], "up": [0.0, 0.0, 1.0]},
        "initial": {"translation": translation, "rotation_vector": rotation},
        "control": {"time_constant": tau, "activation": "simultaneous"},
        "run": {"max_steps": round(2.0 * tau / 0.02)},  # 2τ: past the 1/e point, not to convergence
    })
    outcome = run_scenario(scenario, controller=controller)
    history = outcome.result.history
    relative = inverse(outcome.T_part_desired) @ history.T_part_camera[:, 0]
    error = (np.linalg.norm(so3_log(relative[:, :3, :3]), axis=-1) if offset.startswith("rotation")
             else np.linalg.norm(relative[:, :3, 3], axis=-1))
    below = np.flatnonzero(error < error[0] / math.e)
    assert below.size, f"{controller}: the error on {offset} never fell to 1/e"
    return float(history.time[below[0]])


@pytest.mark.parametrize("tau", [0.5, 1.0])
@pytest.mark.parametrize("offset", list(OFFSETS))
def test_the_papers_law_has_the_time_constant_on_every_dof(offset, tau):
    """Rotation (eq 43, 2μ_u), lateral translation (eq 49, μ_h Σ 1/h_i / 2) and depth (eq 53, μ_l): τ ± 4 %."""
    assert e_folding_time(tau, offset, "plucker") == pytest.approx(tau, rel=0.04)


@pytest.mark.parametrize("controller", ["point-ibvs", "pbvs"])
@pytest.mark.parametrize("offset", ["rotation about x", "lateral y", "depth"])
def test_the_baselines_get_the_same_time_constant(controller, offset):
    """λ = 1/τ: point IBVS (interaction at the taught pose) and PBVS decay at τ too."""
    assert e_folding_time(0.8, offset, controller) == pytest.approx(0.8, rel=0.04)


def test_an_oblique_view_gets_tau_on_average_across_the_view_line():
    """Off the symmetric view the two lateral rates differ; the gains make their mean 1/τ."""
    view = [-1.0, -0.5, -1.5]
    rates = [1.0 / e_folding_time(1.0, offset, "plucker", view) for offset in ("lateral x", "lateral y")]
    assert rates[0] != pytest.approx(rates[1], rel=0.02)  # the view is oblique enough to tell them apart
    assert np.mean(rates) == pytest.approx(1.0, rel=0.08)


def test_gains_from_the_time_constant():
    """μ_u = 1/(2τ), μ_l = 1/τ, μ_h = 2/(τ Σ 1/h_i): for three lines at 0.5 m and τ = 2 s, μ_h = 1/6 m/s."""
    gains = time_constant_gains(2.0, np.array([0.5, 0.5, 0.5]))
    assert (gains.mu_u, gains.mu_l) == (0.25, 0.5)
    assert gains.mu_h == pytest.approx(1.0 / 6.0)


@pytest.mark.parametrize(("tau", "depths", "match"), [
    (0.0, [0.5, 0.5, 0.5], "time_constant = 0.0: must be a finite number ≥ 0.001"),
    (float("nan"), [0.5, 0.5, 0.5], "time_constant = nan"),
    (1.0, [0.5, 0.0, 0.5], "line depths must be 3 finite numbers > 0"),
    (1.0, [0.5, 0.5], "line depths must be 3"),
])
def test_time_constant_gains_reject_bad_input(tau, depths, match):
    with pytest.raises(ScenarioError, match=match):
        time_constant_gains(tau, np.array(depths))


def test_the_scenario_key_sets_every_laws_gains():
    """[control] time_constant replaces μ_u, μ_h, μ_l and [baseline] gain; a bad value names the key."""
    scenario = scenario_from_dict({"desired": {"distance": 0.6, "view_direction": [-1, -1, -1], "up": [0, 0, 1]},
                                   "initial": {"translation": [0.0, 0.0, 0.0], "rotation_vector": [0.0, 0.0, 0.0]},
                                   "control": {"time_constant": 0.5}})
    setup = kinematic_setup(scenario)
    assert setup.baseline.gain == pytest.approx(2.0)
    assert setup.gains.mu_u == pytest.approx(1.0)
    with pytest.raises(ScenarioError, match=r"\[control\] time_constant"):
        scenario_from_dict({"desired": {"distance": 0.6, "view_direction": [-1, -1, -1], "up": [0, 0, 1]},
                            "initial": {"translation": [0.0, 0.0, 0.0], "rotation_vector": [0.0, 0.0, 0.0]},
                            "control": {"time_constant": -1.0}})
