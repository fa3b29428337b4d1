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


def test_a_plain_install_is_numpy_alone_and_runs_the_kinematic_plant(tmp_path):
    """`pip install vs-lines` without extras, in a fresh virtual environment: numpy is its one dependency;
    `vs-lines run --sim kinematic` and `vs-lines sweep --sim kinematic` work; the cell says which extra it needs
    (exit 2), never a traceback."""
    import subprocess
    import sys

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    python, cli = venv / "bin" / "python", venv / "bin" / "vs-lines"
    install = subprocess.run([str(python), "-m", "pip", "install", "-q", str(ROOT)], capture_output=True, text=True,
                             timeout=600, check=False)
    assert install.returncode == 0, install.stderr[-3000:]
    listed = subprocess.run([str(python), "-m", "pip", "list", "--format=freeze"], capture_output=True, text=True,
                            timeout=120, check=True).stdout
    names = {line.split("==")[0].lower() for line in listed.splitlines()} - {"pip", "setuptools", "vs-lines"}
    assert names == {"numpy"}, names

    def vs_lines(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([str(cli), *args], cwd=tmp_path, capture_output=True, text=True, timeout=600,
                              check=False)

    assert vs_lines("run", "--sim", "kinematic", "--scenario", "translation").returncode == 0
    swept = vs_lines("sweep", "--sim", "kinematic", "--runs", "2", "--workers", "1", "--results", "r.jsonl")
    assert swept.returncode == 0, swept.stderr
    cell = vs_lines("run", "--max-steps", "5")
    assert cell.returncode == 2 and 'pip install "vs-lines[cell]"' in cell.stderr and "Traceback" not in cell.stderr
