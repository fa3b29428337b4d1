"""A property of the whole command: whatever a scenario file holds (a valid one with keys given random values
of random types and magnitudes, nested arrays and tables, unknown keys and sections), `vs-lines run --sim
kinematic --max-steps 50` exits 0, 1 or 2, prints no traceback and no RuntimeWarning, and ends in bounded time.
"""

from __future__ import annotations

import json
import math
import signal
import tomllib
import warnings
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from vs_lines.cli import main
from vs_lines.config.scenario import SCHEMA, load_scenario

BASE = tomllib.loads(Path(load_scenario("translation").source).read_text(encoding="utf-8"))
EXAMPLE_TIMEOUT_S = 20  #: one example longer than this hangs

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e300, -1e300, 1e-300, 5e-324, 1e6, 1e7, -1.0, 2.0**63]),
    st.integers(-(2**70), 2**70),
)
plausible = st.one_of(st.floats(0.01, 3.0), st.floats(-0.3, 0.3), st.integers(1, 400),
                      st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3))  # often in range: the run happens
scalars = st.one_of(numbers, st.booleans(), st.text(max_size=6))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=5),
                                                        st.dictionaries(st.text("abxyz", max_size=3), inner,
                                                                        max_size=3)),
                      max_leaves=40)
declared = st.sampled_from([(section, key) for section, table in SCHEMA.items() if section for key in table])
misplaced = st.tuples(st.sampled_from(sorted(set(SCHEMA) - {""}) + ["bogus"]),
                      st.sampled_from(sorted({key for table in SCHEMA.values() for key in table} | {"bogus", ""})))
edit = st.tuples(st.one_of(declared, declared, declared, misplaced), st.one_of(plausible, plausible, values))
edits = edit.map(lambda e: (*e[0], e[1]))


def of_its_kind(section: str, key: str) -> st.SearchStrategy[Any]:
    """Values of the key's own type (a number, a 3- or 5-vector, a choice, ...), of any magnitude."""
    spec = SCHEMA[section][key]
    floats = st.one_of(numbers, st.floats(-3.0, 3.0))
    by_kind = {"float": floats, "int": st.integers(-(2**40), 2**40), "bool": st.booleans(),
               "str": st.text(max_size=8), "vec3": st.lists(floats, min_size=3, max_size=3),
               "vec5": st.lists(floats, min_size=5, max_size=5),
               "choice": st.sampled_from(spec.choices or ("x",)), "floats": st.lists(floats, min_size=1, max_size=7)}
    return by_kind[spec.kind]


typed = declared.flatmap(lambda sk: of_its_kind(*sk).map(lambda value: (*sk, value)))
changes = st.one_of(st.lists(typed, max_size=2), st.lists(edits, max_size=3))


def toml_value(value: Any) -> str:
    """``value`` as a TOML value (arrays and inline tables for the nesting)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else {math.inf: "inf", -math.inf: "-inf"}.get(value, repr(value))
    if isinstance(value, int):
        return str(value) if -(2**63) <= value < 2**63 else repr(float(value))  # TOML integers are 64-bit
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()) + "}"


def scenario_text(edits: list[tuple[str, str, Any]]) -> str:
    """The built-in `translation` scenario with ``edits`` (section, key, value) applied, as TOML."""
    document = {section: dict(table) for section, table in BASE.items() if isinstance(table, dict)}
    for section, key, value in edits:
        document.setdefault(section, {})[key] = value
    return "".join(f"[{section}]\n" + "".join(f"{json.dumps(k)} = {toml_value(v)}\n" for k, v in table.items())
                   for section, table in document.items())


def _hang(signum, frame):
    raise TimeoutError(f"one example ran longer than {EXAMPLE_TIMEOUT_S} s")


# derandomize: the same 300 examples on every run, so that CI is reproducible (a random draw found the tiny
# fovy below, now tests/test_camera_intrinsics.py); to explore further, run with derandomize=False.
@settings(max_examples=300, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(changes)
def test_any_scenario_file_ends_in_0_1_or_2_without_a_traceback(tmp_path, capsys, edits):
    """Random values, types and nesting in a scenario: exit 0, 1 or 2; no traceback, no RuntimeWarning, no hang;
    exit 2 says `vs-lines: error:` and why."""
    path = tmp_path / "random.toml"
    path.write_text(scenario_text(edits), encoding="utf-8")
    previous = signal.signal(signal.SIGALRM, _hang)
    signal.alarm(EXAMPLE_TIMEOUT_S)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            status = main(["run", "--sim", "kinematic", "--scenario", str(path), "--max-steps", "50"])
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    err = capsys.readouterr().err
    event(f"exit {status}")
    assert status in (0, 1, 2) and "Traceback" not in err
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)], [str(w.message) for w in caught]
    assert status != 2 or err.startswith("vs-lines: error:")


@pytest.mark.parametrize("value", ["1e300", "-1e300", "1e-300", "nan", "inf"])
@pytest.mark.parametrize("key", [("control", "mu_u"), ("control", "time_constant"), ("initial", "translation"),
                                 ("desired", "distance"), ("run", "dt")])
def test_extreme_numbers_are_refused_by_name(tmp_path, capsys, key, value):
    """The values the issue found (mu_u = 1e300, time_constant = 1e-300, a translation of 1e300, ...) exit 2
    naming the key, or run (a translation of 1e-300 starts at the goal); never a math domain error."""
    section, name = key
    number = float(value)
    edit = [number] * 3 if name == "translation" else number
    path = tmp_path / "extreme.toml"
    path.write_text(scenario_text([(section, name, edit)]), encoding="utf-8")
    status = main(["run", "--sim", "kinematic", "--scenario", str(path), "--max-steps", "50"])
    err = capsys.readouterr().err
    assert status in (0, 1, 2) and "Traceback" not in err
    assert status != 2 or f"[{section}] {name}" in err
