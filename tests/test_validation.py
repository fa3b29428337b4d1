"""The one validator of configuration values: ranges, kinds and the message form shared by every dataclass."""

from __future__ import annotations

import numpy as np
import pytest

from vs_lines.control import Gains, ScheduleConfig
from vs_lines.errors import GeometryError, ScenarioError, VsLinesError
from vs_lines.validation import Spec, check_fields

POSITIVE = Spec("float", 1.0, 0.0, 2.0, open_low=True, unit="m")


@pytest.mark.parametrize("value", [1e-9, 1, 2.0, np.float64(0.5)])
def test_a_number_in_range_is_returned_as_float(value):
    """Values inside (0, 2] pass, ints and numpy floats included, and come back as Python floats."""
    checked = POSITIVE.check(value, "x")
    assert checked == float(value) and type(checked) is float


@pytest.mark.parametrize("value", [0.0, -1.0, 2.0001, float("nan"), float("inf"), True, "1", None, [1.0]])
def test_a_number_out_of_range_or_of_the_wrong_kind_names_field_value_and_range(value):
    """Bounds, NaN, infinities, booleans, strings all fail with one message form and the field kept."""
    with pytest.raises(GeometryError, match=r"^x = .*: must be a finite number > 0 and ≤ 2 \[m\]$") as info:
        POSITIVE.check(value, "x", GeometryError)
    assert info.value.field == "x"


def test_integers_vectors_choices_and_booleans():
    """Each kind accepts its values and refuses the others."""
    steps = Spec("int", low=1, high=10)
    assert steps.check(3, "n") == 3
    for bad in (0, 11, 3.0, True):
        with pytest.raises(VsLinesError, match=r"^n = .*: must be an integer ≥ 1 and ≤ 10$"):
            steps.check(bad, "n")
    vector = Spec("vec3", unit="m")
    checked = vector.check([1, 2, 3], "p")
    assert checked.shape == (3,) and not checked.flags.writeable
    for bad in ([1, 2], [1, 2, float("nan")], np.zeros((3, 1)), "abc", [1, 2, "3"]):
        with pytest.raises(VsLinesError, match=r"must be 3 finite numbers \[m\]$"):
            vector.check(bad, "p")
    choice = Spec("choice", choices=("a", "b"))
    assert choice.check("b", "c") == "b"
    with pytest.raises(VsLinesError, match=r"^c = 'z': must be one of a, b$"):
        choice.check("z", "c")
    with pytest.raises(VsLinesError, match="true or false"):
        Spec("bool").check(1, "flag")
    assert Spec("float", high=1.0, open_high=True).describe() == "a finite number < 1"


def test_floats_take_one_number_or_a_list_each_in_range():
    """``floats``: a number (as float) or a non-empty list (as a read-only array), every entry in range."""
    spec = Spec("floats", low=0.0, open_low=True, unit="rad/s")
    assert spec.check(2, "v") == 2.0 and isinstance(spec.check(2, "v"), float)
    np.testing.assert_array_equal(spec.check([1, 2.5], "v"), [1.0, 2.5])
    for bad in ([], [1, 0], [1, "2"], 0, float("inf"), True):
        with pytest.raises(VsLinesError, match="must be a finite number, or a list of them, each > 0 \\[rad/s\\]"):
            spec.check(bad, "v")


def test_library_messages_name_the_field_without_cli_or_scenario_wording():
    """The dataclasses' errors name the field, the value and the range; the scenario layer adds the rest."""
    with pytest.raises(ScenarioError) as info:
        Gains(mu_u=-1)
    assert str(info.value) == "mu_u = -1: must be a finite number > 0 [1/s]"
    with pytest.raises(ScenarioError) as info:
        ScheduleConfig("cascade")
    assert str(info.value) == "mode = 'cascade': must be one of sequential, simultaneous, smooth"
    assert "[" not in str(info.value).split(":")[0] and "--" not in str(info.value)


def test_check_fields_may_name_a_field_as_its_option():
    """``names`` gives a field the name its messages show (a command's option); the field keeps its value."""
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Runs:
        runs: int = 1
        scale: float = 1

    specs = {"runs": Spec("int", low=1), "scale": Spec("float", low=0.0)}
    with pytest.raises(ScenarioError, match=r"^--runs = 0: must be an integer ≥ 1$") as caught:
        check_fields(Runs(runs=0), specs, ScenarioError, {"runs": "--runs"})
    assert caught.value.field == "--runs"
    runs = Runs(runs=3, scale=2)
    check_fields(runs, specs, ScenarioError, {"runs": "--runs"})
    assert runs.runs == 3 and isinstance(runs.scale, float)
