"""The one validator of configuration values: a :class:`Spec` says what a value may be (a number in a range, an
integer in a range, a boolean, a string, a 3- or 5-vector or a choice), its default and its unit, and checks it.

Every config dataclass (gains, schedules, sensors, cell, perturbations, vision, damped least squares, the
simulator's setup, sweeps, welds, recordings) and the scenario schema check their values through it, so a range
is written once and every message has one form::

    mu_u = -1: must be a finite number > 0 [1/s]

Messages name the field and the value, never where it came from (an option, a file): the caller that knows
adds that context (see :mod:`vs_lines.config.scenario`). The error type is the caller's; the field is kept on
the error (:attr:`vs_lines.errors.VsLinesError.field`) so the caller can map it to its own key.

Imports numpy only: every room may use it.
"""

from __future__ import annotations

import difflib
import math
import numbers
import reprlib
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from vs_lines.errors import VsLinesError

KINDS = ("float", "int", "bool", "str", "vec3", "vec5", "choice", "floats")
_LENGTHS = {"vec3": 3, "vec5": 5}  # entries of each vector kind
#: No number of a configuration (in SI units: m, rad, s, 1/s, px) is larger than this in magnitude, whatever
#: its own range: beyond it squares and products overflow (1e300 m, a gain of 1e300) and the maths fails.
MAGNITUDE = 1e6


@dataclass(frozen=True)
class Spec:
    """What one configuration value may be.

    Attributes:
        kind: one of :data:`KINDS` (``floats``: one number or a list of them, each in the range).
        default: the default value (None: the value is required).
        low, high: bounds of a number or integer (None: unbounded).
        open_low, open_high: whether ``low`` / ``high`` themselves are excluded.
        choices: the valid values of a ``choice``.
        unit: SI unit shown in messages, e.g. ``"m"``, ``"1/s"``, ``"deg"``.
    """

    kind: str
    default: Any = None
    low: float | None = None
    high: float | None = None
    open_low: bool = False
    open_high: bool = False
    choices: tuple[str, ...] = ()
    unit: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"Spec kind must be one of {KINDS}, got {self.kind!r}")

    def with_default(self, default: Any) -> Spec:
        """The same range with another default."""
        return replace(self, default=default)

    def describe(self) -> str:
        """The valid values in words: ``a finite number > 0 and ≤ 179 [deg]``."""
        unit = f" [{self.unit}]" if self.unit else ""
        if self.kind == "choice":
            return "one of " + ", ".join(self.choices)
        if self.kind in _LENGTHS:
            return f"{_LENGTHS[self.kind]} finite numbers{unit}"
        if self.kind == "bool":
            return "true or false"
        if self.kind == "str":
            return "a string without NUL characters"
        low = "" if self.low is None else f"{'>' if self.open_low else '≥'} {self.low:g}"
        high = "" if self.high is None else f"{'<' if self.open_high else '≤'} {self.high:g}"
        bounds = " and ".join(b for b in (low, high) if b)
        name = {"int": "an integer", "floats": "a finite number, or a list of them, each"}.get(self.kind,
                                                                                             "a finite number")
        return f"{name}{' ' + bounds if bounds else ''}{unit}"

    def check(self, value: Any, name: str, error: type[VsLinesError] = VsLinesError) -> Any:
        """``value`` validated and normalised (floats as float, vectors as read-only (3,) or (5,) arrays), or an
        ``error`` ``"<name> = <value>: must be <describe()>"`` with ``error.field = name``."""
        if not self._valid(value):
            raise invalid(error, name, value, self.describe())
        if not _within_magnitude(value):
            raise invalid(error, name, value, f"{self.describe()}, of magnitude at most {MAGNITUDE:g}")
        if self.kind == "float" or (self.kind == "floats" and _is_number(value)):
            return float(value)
        if self.kind in _LENGTHS or self.kind == "floats":
            array = np.array(value, dtype=float)
            array.setflags(write=False)
            return array
        return value

    def _valid(self, value: Any) -> bool:
        if self.kind == "bool":
            return isinstance(value, (bool, np.bool_))
        if self.kind == "str":  # a NUL cannot be in a file name, nor reach the system's calls
            return isinstance(value, str) and "\x00" not in value
        if self.kind == "choice":
            return isinstance(value, str) and value in self.choices
        if self.kind in _LENGTHS:
            return _is_vector(value, _LENGTHS[self.kind])
        if self.kind == "floats" and isinstance(value, (list, tuple, np.ndarray)):
            return len(value) > 0 and all(_is_number(v) and math.isfinite(v) and self._in_range(v) for v in value)
        if self.kind == "int" and not _is_integer(value):
            return False
        if not _is_number(value) or not math.isfinite(value):
            return False
        return self._in_range(value)

    def _in_range(self, value: float) -> bool:
        if self.low is not None and (value < self.low or (self.open_low and value == self.low)):
            return False
        return self.high is None or not (value > self.high or (self.open_high and value == self.high))


def invalid(error: type[VsLinesError], name: str, value: Any, expected: str) -> VsLinesError:
    """The error ``"<name> = <value>: must be <expected>"``, remembering ``name`` as its field."""
    shown = value.tolist() if isinstance(value, np.ndarray) else value
    exc = error(f"{name} = {_SHOWN.repr(shown)}: must be {expected}")
    exc.field = name
    return exc


def _shown() -> reprlib.Repr:
    """How a bad value is shown in a message: whole when small, cut short (``...``) when long or deep."""
    shown = reprlib.Repr()  # keyword arguments only from Python 3.12
    shown.maxlevel, shown.maxlist, shown.maxtuple, shown.maxdict = 4, 12, 12, 12
    shown.maxstring = shown.maxother = 60
    return shown


_SHOWN = _shown()


def check_fields(obj: Any, specs: Mapping[str, Spec], error: type[VsLinesError],
                 names: Mapping[str, str] | None = None) -> None:
    """Check the fields of the frozen dataclass ``obj`` named in ``specs`` and store their normalised values.

    ``names`` maps a field to the name its messages give it instead (a command's option: ``--runs``)."""
    for name, spec in specs.items():
        shown = names.get(name, name) if names else name
        object.__setattr__(obj, name, spec.check(getattr(obj, name), shown, error))


def _within_magnitude(value: Any) -> bool:
    """Every number of ``value`` (a number, or a vector or list of them; anything else passes) is at most
    :data:`MAGNITUDE` in magnitude."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return all(_within_magnitude(v) for v in value)
    return not _is_number(value) or _is_integer(value) or abs(value) <= MAGNITUDE


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _is_integer(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def _is_vector(value: Any, length: int) -> bool:
    if isinstance(value, np.ndarray):
        return value.shape == (length,) and value.dtype.kind in "iuf" and bool(np.all(np.isfinite(value)))
    return (isinstance(value, (list, tuple)) and len(value) == length
            and all(_is_number(v) and math.isfinite(v) for v in value))


def did_you_mean(name: str, options: Any, label: str = "valid") -> str:
    """' (did you mean …? valid: …)' for a ``name`` that is not one of ``options`` (case-insensitive match;
    empty options are left out), or ' (valid: …)' when none is close."""
    names = [str(option) for option in options if option]
    matches = difflib.get_close_matches(name, names, n=1) or difflib.get_close_matches(name.lower(), names, n=1)
    listed = ", ".join(names)
    return f" (did you mean {matches[0]!r}? {label}: {listed})" if matches else f" ({label}: {listed})"
