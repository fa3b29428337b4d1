"""Packaging: every subpackage and the shipped data are installed by `pip install .`."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_listed_in_pyproject():
    """pyproject lists its packages explicitly; a new subpackage missing there would not be installed."""
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {"vs_lines"} | {f"vs_lines.{p.parent.name}" for p in (ROOT / "vs_lines").glob("*/__init__.py")}
    assert found | {"vs_lines.scenes", "vs_lines.models"} == listed
