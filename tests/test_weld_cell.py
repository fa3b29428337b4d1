"""Welding in the MuJoCo cell from rendered images: a seam followed end to end (fast, on a sagging part), a
lost line ends the seam with a status that says so and the torch stops, the bent plates' geometry, and the
command line's checks of its options."""

import dataclasses

import mujoco
import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines.cli import main
from vs_lines.config.scenario import load_scenario, scenario_from_dict
from vs_lines.errors import ScenarioError
from vs_lines.loop.setups import cell_loop
from vs_lines.plants import cell_run
from vs_lines.studies import weld as W

SAG = 0.003


@pytest.fixture(scope="module")
def session():
    scenario = load_scenario("complex")
    config = W.weld_cell_config(scenario)
    config = dataclasses.replace(config, part=dataclasses.replace(config.part, seam_sag_m=SAG))
    loop = cell_loop(scenario, render="fast")
    opened = cell_run.open_session(config, loop.profile, loop.imaging, render_ahead=loop.render_ahead)
    yield opened, loop
    opened.renderer.close()


def test_the_bent_floor_plate_drops_each_seam_by_the_sag_field(session):
    cell = session[0].cell
    T = cell.config.part.T_world_part
    for s in (0.1, 0.39):
        above = T[:3, :3] @ np.array([s, 0.01, 0.3]) + T[:3, 3]
        geom = np.zeros(1, np.int32)
        distance = mujoco.mj_ray(cell.model, cell.data, above, T[:3, :3] @ [0.0, 0.0, -1.0],
                                 np.array([1, 0, 0, 0, 0, 0], np.uint8), 1, -1, geom)
        assert distance == pytest.approx(0.3 + SAG * ((s / 0.4) ** 2 + (0.01 / 0.4) ** 2), abs=5e-6)


def test_a_seam_is_followed_end_to_end_from_the_images(session):
    """Seam x of a part whose seams sag 3 mm, at 100 mm/s (a short test): within the issue's bounds."""
    opened, loop = session
    settings = W.WeldSettings(speed_m_s=0.1, seams=("x",))
    T_world_part = opened.cell.config.part.T_world_part
    weld = W.weld_seam(opened, loop, settings, 0, T_world_part)
    entry = W.seam_summary(weld, settings, T_world_part, SAG)
    assert entry["status"] == "welded", entry
    assert entry["length_m"] > 0.37
    assert entry["rms_lateral_mm"] < 0.3 and entry["rms_standoff_mm"] < 0.3
    assert entry["max_lateral_mm"] < 0.5 and entry["max_standoff_mm"] < 0.5
    assert abs(entry["speed_error_pct"]) < 5.0
    measured_sag = weld.path[-1, 2] - T_world_part[2, 3]  # the seam as measured sags as it really does
    assert measured_sag == pytest.approx(-SAG, abs=3e-4)


def test_a_lost_line_ends_the_seam_with_its_status_and_the_torch_stops(session, monkeypatch):
    opened, loop = session
    frames = {"n": 0}
    render = opened.camera.frame

    def failing_camera():
        frames["n"] += 1
        image = render()
        return image if frames["n"] < 80 else np.zeros_like(image)  # the lens goes dark mid-seam

    monkeypatch.setattr(opened.camera, "frame", failing_camera)
    settings = W.WeldSettings(speed_m_s=0.1, seams=("y", "z"))
    welds = W.weld_part(opened, loop, settings, opened.cell.config.part.T_world_part)
    assert [w.name for w in welds] == ["y"]  # the next seam is not welded
    weld = welds[0]
    assert weld.status == "lost_features"
    assert "seam y" in weld.message and "nothing welded blind" in weld.message
    entry = W.seam_summary(weld, settings, opened.cell.config.part.T_world_part, SAG)
    assert 0.0 < entry["length_m"] < 0.1  # it stopped where the line was lost
    assert len(weld.time) < 80


def test_a_seam_that_is_not_where_the_cell_believes_is_not_welded(session):
    opened, loop = session
    T = opened.cell.config.part.T_world_part.copy()
    T[:3, 3] += T[:3, :3] @ np.array([0.0, 0.03, -0.03])  # the believed seam 4 cm off the real one
    weld = W.weld_seam(opened, loop, W.WeldSettings(speed_m_s=0.1, seams=("x",)), 0, T)
    assert weld.status == "lost_features"
    assert "no seam where the cell believes it" in weld.message
    assert len(weld.time) == 0


@pytest.mark.parametrize("option, value, says", [("--seams", "x,w", "--seams"), ("--speed", "0", "speed_m_s"),
                                                ("--speed", "500", "speed_m_s"),
                                                ("--placement-error", "0.5,3", "--placement-error")])
def test_bad_weld_options_exit_2_naming_them(option, value, says, capsys, tmp_path):
    assert main(["weld", option, value, "--summary", str(tmp_path / "s.json")]) == 2
    assert says in capsys.readouterr().err


def test_the_sag_key_is_validated():
    with pytest.raises(ScenarioError, match="seam_sag_mm"):
        scenario_from_dict({"desired": {"distance": 0.6, "view_direction": [-1, -1, -1], "up": [0, 0, 1]},
                            "initial": {"translation": [0, 0, 0], "rotation_vector": [0, 0, 0]},
                            "part": {"seam_sag_mm": 50.0}})
    assert vc.CellConfig().part.seam_sag_m == 0.0


def test_a_weld_is_recorded_with_its_beads_and_errors(tmp_path):
    from vs_lines.cell.seams import seam_points
    from vs_lines.studies.weld_recording import record_weld

    s = np.linspace(0.02, 0.38, 30)
    T_world_part = np.eye(4)
    tips = seam_points(0, s, 0.0, 0.4)[0] + 0.015 * np.array([0.0, 1.0, 1.0]) / np.sqrt(2)
    axes = np.tile(-np.array([0.0, 1.0, 1.0]) / np.sqrt(2), (30, 1))
    weld = W.SeamWeld("x", "welded", "", 30, s / 0.01, tips, axes, seam_points(0, s, 0.0, 0.4)[0])
    run = W.WeldRun({}, [weld], T_world_part, 0.0, W.WeldSettings(), 0.4)
    path = tmp_path / "weld.rrd"
    record_weld(path, run, np.array([[415.7, 0, 319.5], [0, 415.7, 239.5], [0, 0, 1]]), 640, 480)
    assert path.stat().st_size > 1000
