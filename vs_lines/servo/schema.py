"""A small declarative validator for scenario files: every key typed, ranged and documented, unknown keys
answered with a did-you-mean. Messages name the file, the key, the bad value and the valid range; all the
problems of a file are reported together, one per line."""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from typing import Any

from vs_lines.errors import ScenarioError


@dataclass(frozen=True)
class Key:
    """One scenario key: its kind, its range or choices, its default (None: required) and unit."""

    kind: str  #: "float", "int", "bool", "str", "vec3" or "choice"
    default: Any = None
    low: float | None = None  #: inclusive lower bound (floats, ints)
    high: float | None = None  #: inclusive upper bound
    open_low: bool = False  #: lower bound excluded
    choices: tuple[str, ...] = ()
    unit: str = ""
    doc: str = ""

    def describe(self) -> str:
        """The valid range in words, for messages and the README."""
        if self.kind == "choice":
            return "one of " + ", ".join(self.choices)
        if self.kind == "vec3":
            return "a list of 3 numbers" + (f" [{self.unit}]" if self.unit else "")
        if self.kind in ("bool", "str"):
            return {"bool": "true or false", "str": "a string"}[self.kind]
        low = "" if self.low is None else f"{'>' if self.open_low else '≥'} {self.low:g}"
        high = "" if self.high is None else f"≤ {self.high:g}"
        bounds = " and ".join(b for b in (low, high) if b)
        name = "an integer" if self.kind == "int" else "a number"
        return f"{name}{' ' + bounds if bounds else ''}{f' [{self.unit}]' if self.unit else ''}"

    def check(self, value: Any, where: str) -> Any:
        """The validated value, or a :class:`ScenarioError` naming ``where``."""
        problem = self._problem(value)
        if problem:
            raise ScenarioError(f"{where} = {value!r}: {problem}; expected {self.describe()}")
        if self.kind == "float":
            return float(value)
        if self.kind == "vec3":
            return tuple(float(v) for v in value)
        return value

    def _problem(self, value: Any) -> str:
        if self.kind == "bool":
            return "" if isinstance(value, bool) else "not a boolean"
        if self.kind == "str":
            return "" if isinstance(value, str) else "not a string"
        if self.kind == "choice":
            return "" if value in self.choices else "unknown choice"
        if self.kind == "vec3":
            ok = isinstance(value, list) and len(value) == 3 and all(_is_number(v) for v in value)
            return "" if ok and all(math.isfinite(v) for v in value) else "not 3 finite numbers"
        if self.kind == "int" and not (isinstance(value, int) and not isinstance(value, bool)):
            return "not an integer"
        if not _is_number(value) or not math.isfinite(value):
            return "not a finite number"
        if self.low is not None and (value < self.low or (self.open_low and value == self.low)):
            return "below the valid range"
        if self.high is not None and value > self.high:
            return "above the valid range"
        return ""


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def validate(data: dict[str, Any], schema: dict[str, dict[str, Key]], source: str) -> dict[str, dict[str, Any]]:
    """Check ``data`` (a parsed TOML document) against ``schema`` and fill in defaults.

    Top-level keys that are not tables belong to the section ``""``. Every problem is collected (unknown
    sections and keys, bad values, missing keys) and reported together in one :class:`ScenarioError`, one
    per line, so that a file with several mistakes is fixed in one pass.
    """
    problems: list[str] = []
    sections: dict[str, dict[str, Any]] = {"": {}}
    for name, value in data.items():
        if isinstance(value, dict):
            if name not in schema or name == "":
                problems.append(f"{source}: unknown section [{name}]{_did_you_mean(name, schema)}")
            else:
                sections[name] = value
        else:
            sections[""][name] = value
    result: dict[str, dict[str, Any]] = {}
    for section, keys in schema.items():
        given = sections.get(section, {})
        for key in given:
            if key not in keys:
                label = f"[{section}] {key}" if section else key
                problems.append(f"{source}: unknown key {label}{_did_you_mean(key, keys)}")
        result[section] = {}
        for key, spec in keys.items():
            label = f"{source}: [{section}] {key}" if section else f"{source}: {key}"
            if key in given:
                try:
                    result[section][key] = spec.check(given[key], label)
                except ScenarioError as exc:
                    problems.append(str(exc))
            elif spec.default is None:
                problems.append(f"{label} is missing; expected {spec.describe()}")
            else:
                result[section][key] = spec.default
    if len(problems) > 1:
        raise ScenarioError(f"{source}: {len(problems)} problems\n" + "\n".join(problems))
    if problems:
        raise ScenarioError(problems[0])
    return result


def _did_you_mean(name: str, options: Any) -> str:
    matches = difflib.get_close_matches(name, [o for o in options if o], n=1)
    valid = ", ".join(o for o in options if o)
    return f" (did you mean {matches[0]!r}? valid: {valid})" if matches else f" (valid: {valid})"
