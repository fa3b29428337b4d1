"""The examples in examples/ and the Python blocks of the README and the docs run as documented (short budgets
here)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def run_python(args: list[str], cwd: Path, extra_path: Path | None = None) -> subprocess.CompletedProcess[str]:
    """``python ARGS`` with this checkout first on the path (and ``extra_path`` before it)."""
    paths = [str(p) for p in (extra_path, ROOT) if p is not None] + [os.environ.get("PYTHONPATH", "")]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(paths), "MUJOCO_GL": "egl"}
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300,
                          check=False)


def test_your_own_law_runs_next_to_the_papers(tmp_path):
    """Both laws converge on the lines; the hand-written one, without the laser, leaves the depth off (mm)."""
    result = run_python([str(EXAMPLES / "your_own_law.py")], tmp_path)
    assert result.returncode == 0, result.stderr
    rows = {line.split()[0]: line.split() for line in result.stdout.splitlines()[1:]}
    assert rows["plucker"][1] == rows["lines_only"][1] == "converged"
    assert float(rows["plucker"][-1]) < 1e-6 < 1e-3 < float(rows["lines_only"][-1])


def test_a_scenario_built_in_code_converges(tmp_path):
    """The scenario from a dictionary runs in the kinematic simulator to the taught pose."""
    result = run_python([str(EXAMPLES / "scenario_in_code.py")], tmp_path)
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout.splitlines()[-1])
    assert summary["scenario"] == "tilted-start" and summary["status"] == "converged"
    assert summary["final"]["translation_error_m"] < 1e-6


def test_a_scenario_built_in_code_runs_in_the_cell(tmp_path):
    """--cell runs the same dictionary in the MuJoCo cell from rendered images (a few cycles here)."""
    result = run_python([str(EXAMPLES / "scenario_in_code.py"), "--cell", "--max-steps", "5"], tmp_path)
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout.splitlines()[-1])
    assert summary["sim"] == "mujoco" and summary["steps"] == 5


def test_a_custom_cell_built_in_code_runs_teach_and_servo(tmp_path):
    """examples/custom_cell.py builds the Panda's cell with a calibrated camera and a moved part, teaches it and
    servoes it (a few cycles here; the README reports full runs), and reports the arm it used."""
    result = run_python([str(EXAMPLES / "custom_cell.py"), "--robot", "panda", "--max-steps", "5"], tmp_path)
    assert result.returncode == 0, result.stderr
    outcome = json.loads(result.stdout.splitlines()[-1])
    assert outcome["robot"] == "Panda" and outcome["steps"] == 5 and outcome["status"] == "max_steps"
    assert "Panda (7 joints)" in result.stdout


def test_the_batch_study_tabulates_and_plots(tmp_path):
    """The sweep's records come back as a table (a row per law) and a PNG plot."""
    result = run_python([str(EXAMPLES / "batch_study.py"), "--runs", "3", "--workers", "1"], tmp_path)
    assert result.returncode == 0, result.stderr
    assert re.search(r"^\| plucker \| \d/3 ", result.stdout, re.MULTILINE)
    assert (tmp_path / "study.png").read_bytes().startswith(b"\x89PNG")
    assert len((tmp_path / "study.jsonl").read_text().splitlines()) == 6


def test_the_batch_study_says_when_matplotlib_is_missing(tmp_path):
    """Without matplotlib the table is still printed and the example names the package to install."""
    fake = tmp_path / "no-matplotlib" / "matplotlib"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("raise ImportError('matplotlib hidden by the test')\n", encoding="utf-8")
    result = run_python([str(EXAMPLES / "batch_study.py"), "--runs", "2", "--workers", "1"], tmp_path,
                        extra_path=fake.parent)
    assert result.returncode == 0, result.stderr
    assert 'pip install "vs-lines[figures]"' in result.stderr and "| plucker |" in result.stdout
    assert not (tmp_path / "study.png").exists()


#: The pages whose ```python blocks are run: the README and every page of the docs site.
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def python_blocks(page: Path) -> list[str]:
    """The ```python blocks of ``page``, in order."""
    return re.findall(r"^```python\n(.*?)^```", page.read_text(encoding="utf-8"), re.MULTILINE | re.DOTALL)


BLOCKS = [(page, i, block) for page in PAGES for i, block in enumerate(python_blocks(page))]


def test_the_readme_and_the_docs_have_python_examples():
    """Sanity: the extraction finds the README's block and the Python API page's."""
    pages = {page.name for page, _, _ in BLOCKS}
    assert {"README.md", "python.md", "recordings.md"} <= pages and len(BLOCKS) >= 8


@pytest.mark.parametrize("page, index, block", BLOCKS,
                         ids=[f"{page.relative_to(ROOT)}:{index + 1}" for page, index, _ in BLOCKS])
def test_every_python_block_of_the_readme_and_the_docs_runs_alone(page, index, block, tmp_path):
    """Each ```python block runs on its own, in a fresh interpreter and an empty folder: a reader can paste any
    one of them."""
    script = tmp_path / "block.py"
    script.write_text(block, encoding="utf-8")
    result = run_python([str(script)], tmp_path)
    assert result.returncode == 0, f"{page.name} block {index + 1}:\n{result.stderr}"


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.py")), ids=lambda p: p.name)
def test_every_example_is_run_by_a_test(path):
    """No example goes untested: each file in examples/ is named by a test above."""
    assert path.name in Path(__file__).read_text(encoding="utf-8")
