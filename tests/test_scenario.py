"""Scenario files: the built-ins load, and every kind of bad input names the file, the key and the fix."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from vs_lines.config.scenario import SCHEMA, builtin_scenarios, load_scenario
from vs_lines.errors import ScenarioError
from vs_lines.geometry import pose_error
from vs_lines.loop.setups import cell_config, kinematic_setup

VALID = """
name = "mine"
[desired]
distance = 0.5
view_direction = [-1, -1, -1]
up = [0, 0, 1]
[initial]
translation = [0.1, 0, 0]
rotation_vector = [0, 0, 0]
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scenario.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_builtin_scenarios_are_listed_and_load():
    """translation, rotation and complex ship with the package and validate."""
    assert {"translation", "rotation", "complex"} <= set(builtin_scenarios())
    for name in builtin_scenarios():
        assert load_scenario(name).description


def test_desired_and_initial_poses_follow_the_format(tmp_path):
    """The desired camera sits `distance` from the junction along −view_direction; the initial pose is
    expressed in the desired camera frame."""
    scenario = load_scenario(write(tmp_path, VALID))
    desired, initial = scenario.desired_pose(), scenario.initial_pose()
    assert np.linalg.norm(desired[:3, 3]) == pytest.approx(0.5)
    assert np.allclose(desired[:3, 2], -np.ones(3) / np.sqrt(3))
    assert desired[:3, 1] @ [0, 0, 1] < 0  # image y points opposite to `up`
    translation, rotation = pose_error(initial, desired)
    assert translation == pytest.approx(0.1) and rotation == pytest.approx(0.0)
    assert np.allclose(initial[:3, 3] - desired[:3, 3], desired[:3, 0] * 0.1)  # along the desired camera x
    assert scenario.values["camera"]["width"] == 640  # defaults filled in


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: t.replace("[initial]", "[inital]"), r"unknown section \[inital\].*did you mean 'initial'"),
        (lambda t: t.replace("distance = 0.5", "distanse = 0.5"), r"unknown key \[desired\] distanse.*'distance'"),
        (lambda t: t.replace("distance = 0.5", "distance = -0.5"), r"\[desired\] distance = -0.5.*> 0"),
        (lambda t: t.replace("distance = 0.5", 'distance = "far"'), r"'far': must be a finite number > 0 and ≤ 10"),
        (lambda t: t.replace("up = [0, 0, 1]", "up = [0, 1]"), r"\[desired\] up = \[0, 1\]: must be 3 finite numbers$"),
        (lambda t: t.replace("up = [0, 0, 1]", ""), r"\[desired\] up is missing"),
        (lambda t: t + "[camera]\nfovy = 200\n", r"\[camera\] fovy = 200.*≤ 179"),
        (lambda t: t + "[camera]\nwidth = 64.5\n", r"\[camera\] width = 64.5: must be an integer ≥ 16"),
        (lambda t: t + "[control]\nactivation = \"cascade\"\n", r"activation = 'cascade'.*sequential, simultaneous"),
        (lambda t: t + "[control]\nmu_u = 0\n", r"\[control\] mu_u = 0: must be a finite number > 0 \[1/s\]"),
        (lambda t: t + "[run]\nmax_steps = true\n", r"\[run\] max_steps = True: must be an integer"),
        (lambda t: t.replace("up = [0, 0, 1]", "up = [-1, -1, -1]"), r"\[desired\].*parallel"),
        (lambda t: t + "[camera\n", r"not valid TOML"),
    ],
)
def test_bad_scenarios_raise_clear_errors(tmp_path, edit, message):
    """Each bad value names the file, the section and key, the value and the valid range."""
    path = write(tmp_path, edit(VALID))
    with pytest.raises(ScenarioError, match=message) as info:
        load_scenario(path).desired_pose()
    assert str(path) in str(info.value)


@pytest.mark.parametrize(("section", "key", "value", "message"), [
    ("control", "mu_u", -1.0, r"^SRC: \[control\] mu_u = -1.0: must be a finite number > 0 \[1/s\]$"),
    ("control", "activation", "cascade", r"^SRC: \[control\] activation: mode = 'cascade': must be one of seq"),
    ("camera", "fovy", 200.0, r"^SRC: \[camera\] fovy: fovy_deg = 200.0: must be a finite number > 0 and ≤ 179"),
    ("laser", "baseline", 0.0, r"^SRC: \[laser\] baseline: baseline_m = 0.0: must be a finite number > 0"),
    ("baseline", "interaction_at", "nowhere", r"^SRC: \[baseline\] interaction_at = 'nowhere': must be one of"),
])
def test_library_errors_get_the_scenario_context(section, key, value, message):
    """A value the schema let through but a library dataclass refuses (here: put in after validation) is
    reported with the file and the [section] key it came from, the library's own message kept."""
    scenario = load_scenario("complex")
    values = {name: dict(keys) for name, keys in scenario.values.items()}
    values[section][key] = value
    broken = dataclasses.replace(scenario, source="SRC", values=values)
    with pytest.raises(ScenarioError, match=message):
        kinematic_setup(broken)


def test_the_schema_takes_ranges_and_defaults_from_the_library():
    """The scenario keys of values that the library also validates share its Spec: same range, same default."""
    from vs_lines import settings
    from vs_lines.control.gains import GAIN

    camera, laser, control = SCHEMA["camera"], SCHEMA["laser"], SCHEMA["control"]
    for key, spec in (("fovy", settings.FOVY_DEG), ("width", settings.WIDTH_PX), ("height", settings.HEIGHT_PX)):
        assert (camera[key].low, camera[key].high, camera[key].default) == (spec.low, spec.high, spec.default)
    assert laser["baseline"].describe() == settings.LASER_BASELINE_M.describe()
    assert laser["tilt_deg"].default == settings.LASER_TILT_DEG.default
    assert control["mu_u"].describe() == GAIN.describe()
def test_every_mistake_of_a_file_is_reported_at_once(tmp_path):
    """A file with three mistakes (a misspelt key, a value out of range, a missing key) gets one error that lists
    all three, one per line, each naming the file, the section and key, the value and the valid range."""
    text = VALID.replace("distance = 0.5", "distance = -0.5").replace("up = [0, 0, 1]", "")
    path = write(tmp_path, text + "[camera]\nfovy = 60\nwidht = 800\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    header, *problems = str(info.value).splitlines()
    assert header == f"{path}: 3 problems"
    assert len(problems) == 3 and all(line.startswith(f"{path}: ") for line in problems)
    assert any(re.search(r"unknown key \[camera\] widht \(did you mean 'width'\?", line) for line in problems)
    assert any(re.search(r"\[desired\] distance = -0\.5: must be a finite number > 0", line)
               for line in problems)
    assert any(re.search(r"\[desired\] up is missing; expected 3 finite numbers", line) for line in problems)


def test_a_single_mistake_is_reported_on_one_line(tmp_path):
    """One mistake: one line, no count."""
    path = write(tmp_path, VALID.replace("distance = 0.5", "distance = -0.5"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value).startswith(f"{path}: [desired] distance = -0.5") and "\n" not in str(info.value)


def test_unknown_scenario_name_lists_the_builtins():
    """A name that is neither built in nor a file lists the built-in names."""
    with pytest.raises(ScenarioError, match="complex"):
        load_scenario("compelx")


def test_the_readme_links_the_key_table():
    """The README points to the docs' table of every key (tests/test_key_table.py checks that table)."""
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    assert "](docs/scenario-keys.md)" in readme


def test_part_pose_in_the_cell_comes_from_the_scenario(tmp_path):
    """[part] position and rotation_vector place the part in the cell; a bad vector names the key."""
    source = Path(load_scenario("translation").source).read_text()
    moved = tmp_path / "moved.toml"
    moved.write_text(source + "\n[part]\nposition = [0.9, 0.45, 0.12]\nrotation_vector = [0.0, 0.0, 3.0]\n")
    part = cell_config(load_scenario(moved)).part
    np.testing.assert_allclose(part.position, [0.9, 0.45, 0.12])
    np.testing.assert_allclose(part.rotation_vector, [0.0, 0.0, 3.0])
    default = cell_config(load_scenario("translation")).part
    np.testing.assert_allclose(default.position, [0.95, 0.5, 0.1])
    bad = tmp_path / "bad.toml"
    bad.write_text(source + "\n[part]\nposition = [1, 2]\n")
    with pytest.raises(ScenarioError, match=r"\[part\] position"):
        load_scenario(bad)
