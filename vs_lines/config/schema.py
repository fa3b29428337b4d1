"""A small declarative validator for scenario files: every key typed, ranged and documented, unknown keys
answered with a did-you-mean. Messages name the file, the key, the bad value and the valid range; the kinds
and ranges are :mod:`vs_lines.validation`'s, shared with the library's config dataclasses. All the problems
of a file are reported together, one per line."""

from __future__ import annotations

import json
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from vs_lines.errors import ScenarioError, VsLinesError
from vs_lines.plants import names
from vs_lines.validation import Spec, did_you_mean

#: The plants (``--sim``) a key may be honoured by: every registered one, unless the key says otherwise.
PLANTS = names()


@dataclass(frozen=True)
class Key(Spec):
    """One scenario key: a :class:`~vs_lines.validation.Spec` (kind, range or choices, default — None:
    required, unless ``optional`` —, unit) and its documentation."""

    doc: str = ""
    optional: bool = False  #: may be absent with no default: the value is None and the code derives it
    plants: tuple[str, ...] = PLANTS  #: the plants that honour the key (--sim)

    @classmethod
    def of(cls, spec: Spec, doc: str = "", **changes: Any) -> Key:
        """The key of a library value's ``spec`` (its range defined once, there), with ``changes`` (a default)."""
        values = {f.name: getattr(spec, f.name) for f in fields(spec)}
        return cls(**{**values, **changes}, doc=doc)

    def check(self, value: Any, name: str, error: type[VsLinesError] = ScenarioError) -> Any:
        """The validated value (vectors as tuples), or a :class:`ScenarioError` naming ``name``."""
        checked = super().check(value, name, error)
        vector = self.kind in ("vec3", "vec5") or isinstance(checked, np.ndarray)
        return tuple(checked.tolist()) if vector else checked


def check_plant(schema: dict[str, dict[str, Key]], values: dict[str, dict[str, Any]],
                given: frozenset[tuple[str, str]], plant: str, source: str) -> None:
    """Refuse the keys a file gives that ``plant`` would ignore (each unless given at its default, which the
    plant's behaviour equals), all at once, naming the key, the plant and the fix.

    Raises:
        ScenarioError: one line per key.
    """
    problems = [f"{source}: [{section}] {key} = {_shown(values[section][key])} is not used by --sim {plant} "
                f"(only by --sim {' or '.join(schema[section][key].plants)}); remove it or change the simulator"
                for section, key in sorted(given)
                if section in schema and key in schema[section] and plant not in schema[section][key].plants
                and values[section][key] != schema[section][key].default]
    _raise_all(problems, source)


def _shown(value: Any) -> str:
    """``value`` as the file writes it (``false``, ``"harsh"``, ``[0, 1, 0]``)."""
    return json.dumps(list(value) if isinstance(value, tuple) else value)


def _raise_all(problems: list[str], source: str) -> None:
    """One :class:`ScenarioError` for all ``problems`` (one per line), if any."""
    if len(problems) > 1:
        raise ScenarioError(f"{source}: {len(problems)} problems\n" + "\n".join(problems))
    if problems:
        raise ScenarioError(problems[0])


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
                problems.append(f"{source}: unknown section [{name}]{did_you_mean(name, schema)}")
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
                problems.append(f"{source}: unknown key {label}{did_you_mean(key, keys)}")
        result[section] = {}
        for key, spec in keys.items():
            label = f"{source}: [{section}] {key}" if section else f"{source}: {key}"
            if key in given:
                try:
                    result[section][key] = spec.check(given[key], label)
                except ScenarioError as exc:
                    problems.append(str(exc))
            elif spec.default is None and not spec.optional:
                problems.append(f"{label} is missing; expected {spec.describe()}")
            else:
                result[section][key] = spec.default
    _raise_all(problems, source)
    return result
