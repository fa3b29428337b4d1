"""One sweep per results file: a second one exits 2 saying another holds it; resuming never runs a case twice,
drops a line cut short by a kill, and refuses a file that is not a sweep's."""

from __future__ import annotations

import fcntl
import json
import os
from pathlib import Path

import pytest

from faults.harness import fingerprint, vs_lines

SWEEP = ("sweep", "--workers", "1", "--results", "r.jsonl")


def records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_second_sweep_on_a_held_results_file_exits_2(tmp_path):
    """While another process holds the results file's lock: exit 2 naming the file, the file unchanged."""
    path = tmp_path / "r.jsonl"
    path.write_text("")
    with path.open("r+") as held:
        fcntl.lockf(held.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        done = vs_lines(*SWEEP, "--runs", "2", cwd=tmp_path)
    assert done.status == 2 and "r.jsonl: another sweep is writing it" in done.stderr
    assert path.read_text() == ""


def test_resuming_after_a_kill_mid_line_adds_each_missing_run_once(tmp_path):
    """A file whose last line a kill cut short: that line is dropped, the missing runs are added once each."""
    assert vs_lines(*SWEEP, "--runs", "3", cwd=tmp_path).status == 0
    path = tmp_path / "r.jsonl"
    path.write_text(path.read_text() + '{"run": 3, "controller": "plu')
    done = vs_lines(*SWEEP, "--runs", "5", cwd=tmp_path)
    assert done.status == 0 and json.loads(done.stdout)["runs"] == 5
    assert sorted(r["run"] for r in records(path)) == [0, 1, 2, 3, 4]
    assert set(fingerprint(tmp_path)) == {"r.jsonl"}


def test_a_case_already_twice_in_the_file_counts_once(tmp_path):
    """A results file that holds a case twice (written before sweeps were locked) is summarised once per case
    and gets no third copy."""
    assert vs_lines(*SWEEP, "--runs", "2", cwd=tmp_path).status == 0
    path = tmp_path / "r.jsonl"
    path.write_text(path.read_text() * 2)
    done = vs_lines(*SWEEP, "--runs", "2", cwd=tmp_path)
    assert done.status == 0 and json.loads(done.stdout)["runs"] == 2 and len(records(path)) == 4


def test_a_malformed_results_file_is_refused_for_resume_and_report(tmp_path):
    """A results file with a line that is not a JSON object: `sweep` and `report` exit 2 naming the line; the
    file unchanged."""
    path = tmp_path / "r.jsonl"
    path.write_text('{"run": 0}\n[1, 2]\n{"run": 1}\n')
    before = fingerprint(tmp_path)
    done = vs_lines(*SWEEP, "--runs", "2", cwd=tmp_path)
    assert done.status == 2 and "line 2 is not a JSON record" in done.stderr
    done = vs_lines("report", "r.jsonl", cwd=tmp_path)
    assert done.status == 2 and "r.jsonl:1" in done.stderr
    assert fingerprint(tmp_path) == before


def test_a_deeply_nested_results_line_is_refused(tmp_path):
    """A results line nested 100 000 deep (RecursionError in the parser): exit 2, for sweep and report."""
    (tmp_path / "r.jsonl").write_text("[" * 100_000 + "]" * 100_000 + "\n")
    for args in (SWEEP + ("--runs", "2"), ("report", "r.jsonl")):
        done = vs_lines(*args, cwd=tmp_path)
        assert done.status == 2 and "r.jsonl" in done.stderr


def test_a_results_file_in_a_read_only_folder_is_refused(tmp_path):
    """A new results file whose folder is read-only: exit 2 before anything runs (as a non-root user)."""
    if os.geteuid() == 0:
        pytest.skip("root writes into read-only folders")
    (tmp_path / "ro").mkdir(mode=0o555)
    done = vs_lines("sweep", "--runs", "2", "--results", "ro/r.jsonl", cwd=tmp_path)
    assert done.status == 2 and "cannot write there" in done.stderr
