"""`vs-lines report RESULTS.jsonl`: the comparison tables of any sweep's results on stdout, its plot with --out,
and bad results files refused with exit 2 and the file and line named."""

from __future__ import annotations

import json
import sys

import pytest

from vs_lines.cli import EXIT_BAD_INPUT, EXIT_CONVERGED, main
from vs_lines.config.scenario import load_scenario
from vs_lines.errors import VsLinesError
from vs_lines.studies.report import condition_cell, controller_table, legend_labels, markdown_report, read_records
from vs_lines.studies.sweep import SweepSpec, sweep

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def record(controller: str, converged: bool, steps: int, error_m: float, **more: object) -> dict[str, object]:
    return {"controller": controller, "converged": converged, "status": "converged" if converged else "max_steps",
            "steps": steps, "sim_time_s": steps * 0.02, "translation_error_m": error_m, "rotation_error_deg": 0.5,
            "scenario": "complex", "sim": "kinematic", "condition": "nominal", "max_translation_m": 0.3,
            "max_rotation_deg": 60.0, **more}


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """A real sweep's results file: two laws, three runs each, two conditions."""
    path = tmp_path_factory.mktemp("sweep") / "results.jsonl"
    for condition in ("nominal", "noise-0.5px"):
        sweep(SweepSpec(load_scenario("translation"), ("plucker", "point-ibvs"), 3, 0, condition=condition),
              path, workers=1)
    return path


def test_the_table_counts_and_takes_medians():
    """Converged 2/3; steps and sim time over the converged runs only; final error over all; '–' for a key the
    records lack (a cell sweep has no path length)."""
    rows = controller_table([record("plucker", True, 100, 1e-3), record("plucker", True, 300, 3e-3),
                             record("plucker", False, 5000, 0.2)])
    assert rows[2] == "| plucker | 2/3 (66.7 %) | 200 | 4 | 0.003 | – | 0 | – | – |"


def test_a_condition_cell_gives_fraction_and_median_errors():
    """Converged fraction and median final error in mm and degrees."""
    assert condition_cell([record("pbvs", True, 1, 2e-3), record("pbvs", False, 1, 4e-3)]) == "50 %, 3 / 0.5"


def test_legends_keep_what_tells_the_sets_apart():
    """Only the parts of the case-set titles that differ label the bars."""
    assert legend_labels(["`c`, kinematic, nominal", "`c`, kinematic, noise-1px"]) == ["nominal", "noise-1px"]
    assert legend_labels(["`c`, kinematic"]) == ["c, kinematic"]


def test_report_prints_a_table_per_case_set_and_the_conditions(results, capsys):
    """One section per condition, a row per law with its 3 runs, then the conditions table."""
    assert main(["report", str(results)]) == EXIT_CONVERGED
    out = capsys.readouterr().out
    assert out == markdown_report(read_records(results), str(results)) + "\n"
    rows = [line.split(" | ")[:2] for line in out.splitlines() if "/3 (" in line]
    assert [name for name, _ in rows] == ["| plucker", "| point-ibvs"] * 2
    assert "## `translation`, kinematic, noise-0.5px, translation ≤ 0.3 m, rotation ≤ 60.0° (6 runs)" in out
    assert "| condition | plucker | point-ibvs |" in out and "\n| noise-0.5px | " in out


def test_report_out_draws_the_plot(results, tmp_path, capsys):
    """--out DIR writes comparison.png there and says so on stderr."""
    assert main(["report", str(results), "--out", str(tmp_path / "figures")]) == EXIT_CONVERGED
    png = tmp_path / "figures" / "comparison.png"
    assert png.read_bytes().startswith(PNG_MAGIC) and png.stat().st_size > 10_000
    assert f"wrote {png}" in capsys.readouterr().err


@pytest.mark.parametrize("content, message", [
    (None, "no such results file"),
    ("", "holds no results"),
    ('{"controller": "plucker", "converged": true, "status": "converged"}\n{"controller": ', ":2: not a JSON line"),
    ("[1, 2]\n", ":1: expected a JSON object, got list"),
    ('{"controller": "plucker"}\n', ":1: not a sweep record: lacks converged, status"),
])
def test_bad_results_exit_2_naming_the_file_and_line(tmp_path, capsys, content, message):
    """A missing file, an empty file, a malformed line or a line that is not a sweep record: exit 2, one line
    naming the file (and line), no traceback."""
    path = tmp_path / "results.jsonl"
    if content is not None:
        path.write_text(content, encoding="utf-8")
    assert main(["report", str(path)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert f"{path}" in err and message in err and "Traceback" not in err


def test_without_matplotlib_the_plot_says_how_to_get_it(tmp_path, monkeypatch, capsys):
    """--out without matplotlib installed: exit 2 with the install command (the tables are still printed)."""
    path = tmp_path / "results.jsonl"
    path.write_text(json.dumps(record("plucker", True, 10, 1e-3)) + "\n", encoding="utf-8")
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib → ImportError
    assert main(["report", str(path), "--out", str(tmp_path)]) == EXIT_BAD_INPUT
    captured = capsys.readouterr()
    assert 'pip install "vs-lines[figures]"' in captured.err and "| plucker | 1/1" in captured.out


def test_read_records_never_skips_a_line(tmp_path):
    """Unlike a resuming sweep (which drops a cut-off last line), the report refuses it."""
    path = tmp_path / "r.jsonl"
    path.write_text(json.dumps(record("plucker", True, 1, 0.0)) + "\n" + '{"cut', encoding="utf-8")
    with pytest.raises(VsLinesError, match=r"r\.jsonl:2:"):
        read_records(path)
