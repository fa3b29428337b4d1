"""Dependency edges (docs/architecture.md): kinematic runs, kinematic sweeps and `vs-lines scenarios` need none of
MuJoCo, Pinocchio, OpenCV or rerun, and only the rooms that own them import them.

The commands run in subprocesses where those packages cannot be imported (a ``sys.meta_path`` finder that
refuses them is installed before vs_lines is imported; sweep workers are forked and inherit it)."""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("mujoco", "pinocchio", "cv2", "rerun")
BLOCKED_MAIN = f"""
import importlib.abc, sys

class Blocker(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {HEAVY!r}:
            raise ImportError(f"{{name}} is blocked by tests/test_imports.py")
        return None

sys.meta_path.insert(0, Blocker())
from vs_lines.cli import main
code = main(sys.argv[1:])
loaded = sorted({{m.split(".")[0] for m in sys.modules}} & set({HEAVY!r}))
assert not loaded, loaded
sys.exit(code)
"""


def run_blocked(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    """``vs-lines ARGS`` through vs_lines.cli.main with the heavy packages unimportable."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-c", BLOCKED_MAIN, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=300, check=False)


def test_the_blocker_bites(tmp_path):
    """Sanity: a command that needs MuJoCo fails under the blocker, naming the blocked import."""
    result = run_blocked(["snapshot", "--out", str(tmp_path)], tmp_path)
    assert result.returncode != 0 and "is blocked by tests/test_imports.py" in result.stderr


def test_kinematic_run_needs_no_heavy_package(tmp_path):
    """`vs-lines run --sim kinematic --max-steps 50` runs (exit 1: not converged in 50 steps) and prints its
    summary."""
    result = run_blocked(["run", "--sim", "kinematic", "--max-steps", "50"], tmp_path)
    assert result.returncode == 1, result.stderr
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert summary["sim"] == "kinematic" and summary["steps"] == 50 and summary["status"] == "max_steps"


def test_scenarios_needs_no_heavy_package(tmp_path):
    """`vs-lines scenarios` lists the built-ins."""
    result = run_blocked(["scenarios"], tmp_path)
    assert result.returncode == 0, result.stderr
    assert {line.split()[0] for line in result.stdout.splitlines()} >= {"translation", "rotation", "complex"}


def test_kinematic_sweep_needs_no_heavy_package(tmp_path):
    """A tiny kinematic sweep, in a worker process, writes its records and its summary."""
    results = tmp_path / "sweep.jsonl"
    result = run_blocked(["sweep", "--sim", "kinematic", "--scenario", "translation", "--runs", "2",
                          "--workers", "1", "--results", str(results)], tmp_path)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.strip().splitlines()[-1])["runs"] == 2
    assert len(results.read_text().splitlines()) == 2


#: Who may import each heavy package at module level (paths relative to vs_lines/).
OWNERS = {
    "cv2": lambda p: p.parts[0] == "vision" or (p.parts[0] == "plants" and p.name.startswith("cell_")),
    "rerun": lambda p: p.parts[0] == "record",
    "mujoco": lambda p: p.parts[0] == "cell",
    "pinocchio": lambda p: p.parts[0] == "robot",
}


def module_level_imports(path: Path) -> set[str]:
    """Top-level package names imported outside functions (a lazy import inside a function is allowed)."""
    names: set[str] = set()
    pending: list[ast.AST] = list(ast.parse(path.read_text(encoding="utf-8")).body)
    while pending:
        node = pending.pop()
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
        elif not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            pending.extend(ast.iter_child_nodes(node))
    return names


SOURCES = sorted((ROOT / "vs_lines").rglob("*.py"))


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_only_the_owning_room_imports_a_heavy_package(path):
    """cv2 only in vision (and the cell plant that renders, plants/cell_*.py), rerun only in record, mujoco
    only in cell, pinocchio only in robot; no room imports a sibling that owns one at module level either
    (cell never imports robot and the reverse)."""
    relative = path.relative_to(ROOT / "vs_lines")
    imported = module_level_imports(path)
    for package, may_import in OWNERS.items():
        if package in imported:
            assert len(relative.parts) > 1 and may_import(relative), f"{relative} imports {package}"
    text = path.read_text(encoding="utf-8")
    if relative.parts[0] == "cell":
        assert "vs_lines.robot" not in text, f"{relative} (cell) refers to the robot room"
    if relative.parts[0] == "robot":
        assert "vs_lines.cell" not in text, f"{relative} (robot) refers to the cell room"


def test_the_ast_scan_sees_module_level_imports_only(tmp_path):
    """The scan counts imports at module level, in if/try blocks and classes, not inside functions."""
    source = tmp_path / "m.py"
    source.write_text("import a.b\nfrom c import d\ntry:\n    import e\nexcept ImportError:\n    pass\n"
                      "def f():\n    import g\nclass H:\n    import i\n", encoding="utf-8")
    assert module_level_imports(source) == {"a", "c", "e", "i"}


def test_report_needs_no_heavy_package(tmp_path):
    """`vs-lines report` prints the tables of a results file."""
    results = tmp_path / "r.jsonl"
    results.write_text(json.dumps({"controller": "plucker", "converged": True, "status": "converged", "steps": 9})
                       + "\n", encoding="utf-8")
    result = run_blocked(["report", str(results)], tmp_path)
    assert result.returncode == 0, result.stderr
    assert "| plucker | 1/1 (100.0 %) | 9 |" in result.stdout


def vs_lines_imports(path: Path) -> set[str]:
    """Every vs_lines module ``path`` imports, at module level or inside a function."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("vs_lines"):
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names if alias.name.startswith("vs_lines"))
    return found


#: What the scenario's room may read: the declarations it draws its ranges and defaults from, and the plant
#: registry's names. Never the loop, the plants' glue, the simulators or the studies, which read it.
CONFIG_MAY_IMPORT = ("vs_lines.config", "vs_lines.errors", "vs_lines.validation", "vs_lines.settings",
                     "vs_lines.geometry", "vs_lines.control", "vs_lines.model", "vs_lines.vision.calibration_file")


@pytest.mark.parametrize("path", sorted((ROOT / "vs_lines" / "config").glob("*.py")), ids=lambda p: p.name)
def test_the_scenario_room_reads_no_room_above_it(path):
    """config/ imports declarations only (and the registry's plant names, vs_lines.plants, whose front imports
    the registry alone): the scenario is turned into plain values by the runner (vs_lines.loop.setups), above."""
    allowed = CONFIG_MAY_IMPORT + ("vs_lines.plants",)
    above = sorted(m for m in vs_lines_imports(path) if m != "vs_lines" and not m.startswith(allowed)
                   or m.startswith("vs_lines.plants."))
    assert not above, f"config/{path.name} imports {above}"
