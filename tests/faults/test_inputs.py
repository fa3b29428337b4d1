"""Bad numbers and shapes in the inputs exit 2 naming what is wrong: seeds that are not non-negative integers,
numbers beyond any sane range, non-finite or absurd values in a calibration file, scenario files nested
without end. Each in a subprocess, the inputs unchanged, nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest

from faults.harness import KINEMATIC, fingerprint, scenario_file, vs_lines

CALIBRATION = """%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
"""


@pytest.mark.parametrize("command", [KINEMATIC, ("run", "--render", "fast"), ("sweep", "--runs", "1"),
                                     ("calibrate", "--out", "c.yaml"), ("weld",)])
@pytest.mark.parametrize("seed", ["-1", "1.5", "2147483648"])
def test_a_seed_that_is_not_a_non_negative_integer_exits_2(tmp_path, command, seed):
    """`--seed -1` (and 1.5, 2³¹) on every command that takes one: exit 2 naming the option; nothing written."""
    done = vs_lines(*command, "--seed", seed, cwd=tmp_path)
    assert done.status == 2 and "argument --seed: expected an integer seed in [0, 2147483647]" in done.stderr
    assert fingerprint(tmp_path) == {}


#: A number the maths cannot take, as (what replaces the scenario's `mu_u = 0.8` line, what is appended to it,
#: the key named).
BEYOND_RANGE = {
    "part position": ("mu_u = 0.8", "[part]\nposition = [1e300, 0, 0]\n", "[part] position"),
    "gain": ("mu_u = 1e300", "", "[control] mu_u"),
    "time constant": ("time_constant = 1e-300", "", "[control] time_constant"),
    "arm base": ("mu_u = 0.8", "[robot]\nbase_position = [0, 0, 1e300]\n", "[robot] base_position"),
}


@pytest.mark.parametrize("case", BEYOND_RANGE)
def test_numbers_beyond_their_range_exit_2_in_the_cell(tmp_path, case):
    """Numbers the maths cannot take (1e300 m, a gain of 1e300, τ = 1e-300 s) in a cell run: exit 2 naming the
    key, before the cell is built; the scenario unchanged."""
    line, extra, key = BEYOND_RANGE[case]
    path = scenario_file(tmp_path)
    path.write_text(path.read_text().replace("mu_u = 0.8", line) + extra)
    before = fingerprint(tmp_path)
    done = vs_lines("run", "--scenario", "mine.toml", "--render", "fast", cwd=tmp_path)
    assert done.status == 2 and done.stderr.count("\n") == 1 and key in done.stderr, done.stderr
    assert fingerprint(tmp_path) == before


@pytest.mark.parametrize(("old", "new", "node"), [
    ("rows: 3", "rows: .nan", "camera_matrix.rows"),
    ("500., 0., 320.", ".nan, 0., 320.", "camera_matrix: data must be finite numbers"),
    ("0., 0., 0., 0., 0.", ".inf, 0., 0., 0., 0.", "distortion_coefficients: data must be finite numbers"),
    ("image_width: 640", "image_width: 1e300", "image_width must be an integer in [1, 65536]"),
])
def test_a_calibration_file_with_nan_or_inf_exits_2(tmp_path, old, new, node):
    """`.nan`, `.inf` or 1e300 in a calibration file: exit 2 naming the file and the node."""
    (tmp_path / "cam.yaml").write_text(CALIBRATION.replace(old, new))
    scenario_file(tmp_path, extra='\n[camera]\ncalibration = "cam.yaml"\n')
    before = fingerprint(tmp_path)
    done = vs_lines(*KINEMATIC, "--scenario", "mine.toml", cwd=tmp_path)
    assert done.status == 2 and "cam.yaml" in done.stderr and node in done.stderr
    assert fingerprint(tmp_path) == before


@pytest.mark.parametrize("text", ["x = " + "[" * 50_000 + "]" * 50_000, "x = " + "{a = " * 3000 + "1" + "}" * 3000,
                                  "[initial]\ntranslation = " + "[" * 20 + "]" * 20])
def test_a_scenario_nested_without_end_exits_2(tmp_path, text):
    """Arrays or tables nested 20 to 50 000 deep (RecursionError in the parser or the checks): exit 2."""
    (tmp_path / "deep.toml").write_text(text + "\n")
    done = vs_lines(*KINEMATIC, "--scenario", "deep.toml", cwd=tmp_path, memory_mb=2048)
    assert done.status == 2 and "deep.toml: nested" in done.stderr


@pytest.mark.parametrize("key", ["[camera]\ncalibration", "[robot]\nmodel", "description"])
def test_a_string_with_a_nul_character_exits_2_naming_the_key(tmp_path, key):
    """A NUL in a string key (`"\\u0000"` in TOML; found by the property test in `[camera] calibration`, where
    it reached `os.stat`): exit 2 naming the key, no traceback."""
    section, _, name = key.rpartition("\n")
    text = Path(scenario_file(tmp_path)).read_text(encoding="utf-8")
    if section:
        text += f'\n{section}\n{name} = "cam\\u0000.yaml"\n'
    else:
        text = f'{name} = "a\\u0000b"\n' + "\n".join(line for line in text.splitlines()
                                                    if not line.startswith(f"{name} ="))
    (tmp_path / "mine.toml").write_text(text, encoding="utf-8")
    done = vs_lines(*KINEMATIC, "--scenario", "mine.toml", cwd=tmp_path)
    assert done.status == 2 and name in done.stderr and "without NUL characters" in done.stderr, done.stderr


def test_relative_paths_in_a_scenario_resolve_from_its_folder(tmp_path):
    """`[camera] calibration = "cam.yaml"` beside the scenario, run from another folder: it is found."""
    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "cam.yaml").write_text(CALIBRATION)
    scenario_file(tmp_path / "scenes", extra='\n[camera]\ncalibration = "cam.yaml"\n')
    done = vs_lines(*KINEMATIC, "--scenario", "scenes/mine.toml", cwd=tmp_path)
    assert done.status == 1 and done.summary()["steps"] == 50


def test_a_relative_robot_model_resolves_from_the_scenario_folder(tmp_path):
    """`[robot] model = "arm.urdf"` beside the scenario, run from another folder: that file is read (here a
    broken one, so the message shows which file was read)."""
    from faults.models import urdf

    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "arm.urdf").write_text(urdf(cycle=True))
    scenario_file(tmp_path / "scenes", extra='\n[robot]\nmodel = "arm.urdf"\n')
    done = vs_lines("run", "--scenario", "scenes/mine.toml", "--render", "fast", cwd=tmp_path)
    assert done.status == 2 and f"{tmp_path}/scenes/arm.urdf: its joints form a cycle" in done.stderr


@pytest.mark.parametrize("command", [("weld", "--placement-error", "nan,1"),
                                     ("sweep", "--sim", "mujoco", "--placement-error", "inf,0"),
                                     ("weld", "--part-offset", "nan,1"),  # the old names stay aliases
                                     ("sweep", "--sim", "mujoco", "--part-placement-error", "inf,0")])
def test_a_non_finite_placement_error_exits_2(tmp_path, command):
    """`--placement-error nan,1` on weld or `inf,0` on sweep (or their old names, `--part-offset` and
    `--part-placement-error`): exit 2 naming the option; nothing written."""
    done = vs_lines(*command, cwd=tmp_path)
    assert done.status == 2 and "argument --placement-error/" in done.stderr and command[-2] in done.stderr
    assert "two finite numbers" in done.stderr and fingerprint(tmp_path) == {}
