"""The *Reproducing the paper* tables (README, docs/figures/results.md) are what scripts/reproduce_paper.py makes
of the raw results committed beside them, and its check catches a table edited by hand."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "reproduce_paper.py"


def check(out: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(SCRIPT), "--check", "--out", str(out)], capture_output=True,
                          text=True, timeout=120, check=False)


def test_the_committed_tables_are_the_scripts():
    """CI regenerates the tables from docs/figures/results.jsonl and fails on any difference."""
    done = check(ROOT / "docs" / "figures")
    assert done.returncode == 0, done.stderr


def test_a_table_edited_by_hand_fails_the_check(tmp_path):
    """A figure changed in results.md (not in the raw results) is caught, naming the file."""
    figures = ROOT / "docs" / "figures"
    (tmp_path / "results.jsonl").write_bytes((figures / "results.jsonl").read_bytes())
    edited = (figures / "results.md").read_text(encoding="utf-8").replace("converged", "max_steps", 1)
    (tmp_path / "results.md").write_text(edited, encoding="utf-8")
    done = check(tmp_path)
    assert done.returncode == 1 and f"{tmp_path / 'results.md'}: not what" in done.stderr
