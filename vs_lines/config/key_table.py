"""The scenario keys' table (docs/scenario-keys.md), rendered from their one declaration (:data:`SCHEMA`): the
valid values from each key's kind, range, choices and unit, its default, the plants that alone honour it and
its documentation. ``scripts/write_key_table.py`` writes it; a test checks that the docs' copy is this one."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vs_lines.config.schema import PLANTS, Key

HEADER = ("| section | key | valid values | default | only with | meaning |\n"
          "|---|---|---|---|---|---|\n")
#: The element count of each vector kind.
_LENGTHS = {"vec3": 3, "vec5": 5}


def key_table(schema: Mapping[str, Mapping[str, Key]]) -> str:
    """The markdown table of every key of ``schema``, one row each, in declaration order (a final newline)."""
    rows = [f"| {_section(section)} | `{name}` | {_cell(valid_values(key))} | {_cell(default_text(key))} | "
            f"{_cell(plants_text(key))} | {_cell(key.doc)} |"
            for section, keys in schema.items() for name, key in keys.items()]
    return HEADER + "".join(row + "\n" for row in rows)


def valid_values(key: Key) -> str:
    """The key's valid values in words: ``number > 0, ≤ 10 [m]``, ``3 numbers [m]``, ```a`, `b```."""
    unit = f" [{key.unit}]" if key.unit else ""
    if key.kind == "choice":
        return ", ".join(f"`{choice}`" for choice in key.choices)
    if key.kind == "bool":
        return "`true`, `false`"
    if key.kind == "str":
        return "a string"
    if key.kind in _LENGTHS:
        return f"{_LENGTHS[key.kind]} numbers{unit}"
    low = "" if key.low is None else f"{'>' if key.open_low else '≥'} {number(key.low)}"
    high = "" if key.high is None else f"{'<' if key.open_high else '≤'} {number(key.high)}"
    bounds = ", ".join(b for b in (low, high) if b)
    text = f"{'integer' if key.kind == 'int' else 'number'}{' ' + bounds if bounds else ''}"
    return f"{text}{', or a list of them' if key.kind == 'floats' else ''}{unit}"


def default_text(key: Key) -> str:
    """The key's default as a scenario file writes it; ``required`` (no default) or ``unset`` (optional: the code
    derives the value, as the key's doc says)."""
    if key.default is None:
        return "unset" if key.optional else "required"
    return f"`{value_text(key.default)}`"


def plants_text(key: Key) -> str:
    """The ``--sim`` plants that honour the key when not all do (the others refuse it), else empty."""
    if set(PLANTS) <= set(key.plants):
        return ""
    return ", ".join(f"`--sim {plant}`" for plant in key.plants)


def value_text(value: Any) -> str:
    """A value as a scenario file writes it, numbers short: ``true``, ``0.8``, ``[0, 0, 0.04]``, ``ur5``, ``""``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return number(value)
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    return str(value) if value != "" else '""'


def number(value: float) -> str:
    """``value`` short: ``1`` for 1.0, ``0.001``, ``10000``, ``2147483647``."""
    value = float(value)
    if value.is_integer() and abs(value) < 1e16:
        return str(int(value))
    return repr(value)


def _section(section: str) -> str:
    return f"`[{section}]`" if section else "(top)"


def _cell(text: str) -> str:
    """``text`` safe in a table cell: its pipes escaped, on one line."""
    return " ".join(text.replace("|", "\\|").split())
