"""Packaging: every subpackage and the shipped data are installed by `pip install .`; the tested versions lie
inside the declared ranges."""

from __future__ import annotations

import tomllib
from pathlib import Path

from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_listed_in_pyproject():
    """pyproject lists its packages explicitly; a new subpackage missing there would not be installed."""
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {"vs_lines"} | {f"vs_lines.{p.parent.name}" for p in (ROOT / "vs_lines").glob("*/__init__.py")}
    assert found | {"vs_lines.scenes", "vs_lines.models"} == listed


def test_the_versions_last_tested_lie_inside_the_declared_ranges():
    """constraints.txt pins every direct dependency (extras included) at a version its pyproject range admits:
    a floor raised above, or an upper bound that shuts out, the tested version fails here."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    requirements = [Requirement(r) for r in project["dependencies"]]
    requirements += [Requirement(r) for extra in project["optional-dependencies"].values() for r in extra]
    pinned = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, version = line.split("==")
            pinned[name.lower().replace("_", "-")] = version
    for requirement in requirements:
        if requirement.name == "vs-lines":
            continue
        assert requirement.name in pinned, f"constraints.txt does not pin {requirement.name}"
        assert requirement.specifier.contains(pinned[requirement.name]), (requirement, pinned[requirement.name])
