"""docs/scenario-keys.md's table is the one rendered from the keys' one declaration (SCHEMA): editing either
alone fails here, and ``scripts/write_key_table.py --check`` tells which file to regenerate."""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vs_lines.config.key_table import default_text, key_table, plants_text, valid_values, value_text
from vs_lines.config.scenario import SCHEMA
from vs_lines.config.schema import PLANTS, Key

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "scenario-keys.md"
SCRIPT = ROOT / "scripts" / "write_key_table.py"
BEGIN, END = "<!-- keys: written by scripts/write_key_table.py -->", "<!-- /keys -->"


def docs_table() -> str:
    """The table between the docs page's markers."""
    text = DOC.read_text(encoding="utf-8")
    return text.split(BEGIN + "\n", 1)[1].split(END, 1)[0]


def check(doc: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(SCRIPT), "--check", "--doc", str(doc)], capture_output=True,
                          text=True, timeout=120, check=False)


def test_the_docs_table_is_the_declarations():
    """The committed table is what the declarations render (run scripts/write_key_table.py after editing one)."""
    assert docs_table() == key_table(SCHEMA)


def test_every_key_is_in_the_docs_table_once():
    """One row per declared key, no other."""
    rows = re.findall(r"^\| (\(top\)|`\[(\w+)\]`) \| `(\w+)` \|", docs_table(), re.MULTILINE)
    documented = [("" if top == "(top)" else section, key) for top, section, key in rows]
    declared = [(section, key) for section, keys in SCHEMA.items() for key in keys]
    assert documented == declared


def test_every_key_has_a_doc():
    """No row without a meaning."""
    assert [(s, k) for s, keys in SCHEMA.items() for k, key in keys.items() if not key.doc.strip()] == []


def test_a_declaration_edited_alone_changes_the_table():
    """A doc changed in SCHEMA (not in the docs) no longer matches the committed table."""
    edited = {**SCHEMA, "run": {**SCHEMA["run"], "dt": dataclasses.replace(SCHEMA["run"]["dt"], doc="period")}}
    assert key_table(edited) != docs_table()


def test_the_check_catches_a_table_edited_by_hand(tmp_path):
    """``--check`` passes on the committed page and fails, naming the file, on one edited by hand."""
    assert check(DOC).returncode == 0
    edited = tmp_path / "scenario-keys.md"
    edited.write_text(DOC.read_text(encoding="utf-8").replace("control period", "the control period"),
                      encoding="utf-8")
    done = check(edited)
    assert done.returncode == 1 and f"{edited}: its key table" in done.stderr


def test_the_check_refuses_a_page_without_markers(tmp_path):
    """A page the markers were removed from is an error naming it, not a silent pass."""
    page = tmp_path / "keys.md"
    page.write_text("# Scenario keys\n", encoding="utf-8")
    done = check(page)
    assert done.returncode != 0 and str(page) in done.stderr


@pytest.mark.parametrize(("key", "words"), [
    (Key("float", None, 0.0, 10.0, True, unit="m"), "number > 0, ≤ 10 [m]"),
    (Key("float", 0.0, 0.0, None, unit="s"), "number ≥ 0 [s]"),
    (Key("float", None, optional=True, unit="px"), "number [px]"),
    (Key("int", 5, 1, 10_000_000), "integer ≥ 1, ≤ 10000000"),
    (Key("vec3", None, unit="m"), "3 numbers [m]"),
    (Key("vec5", None), "5 numbers"),
    (Key("floats", None, 0.0, None, True, unit="rad/s"), "number > 0, or a list of them [rad/s]"),
    (Key("choice", "a", choices=("a", "b")), "`a`, `b`"),
    (Key("bool", True), "`true`, `false`"),
    (Key("str", ""), "a string"),
])
def test_valid_values_in_words(key, words):
    assert valid_values(key) == words


def test_defaults_as_a_file_writes_them():
    """Required, unset (the code derives it) or the value: numbers short, vectors as lists, strings bare."""
    assert default_text(Key("float", None)) == "required"
    assert default_text(Key("float", None, optional=True)) == "unset"
    assert default_text(Key("float", 1.0)) == "`1`"
    assert default_text(Key("vec3", (0.0, 0.0, 0.04))) == "`[0, 0, 0.04]`"
    assert default_text(Key("bool", False)) == "`false`"
    assert default_text(Key("str", "")) == '`""`'
    assert value_text("ur5") == "ur5" and value_text(0.001) == "0.001"


def test_plants_named_only_when_not_all():
    assert plants_text(Key("bool", True)) == ""
    assert plants_text(Key("bool", True, plants=(PLANTS[0],))) == f"`--sim {PLANTS[0]}`"


def test_a_pipe_in_a_doc_stays_in_its_cell():
    """|s−s*| would end the cell: it is escaped."""
    table = key_table({"run": {"tol": Key("float", 1.0, doc="|s−s*| within this")}})
    assert table.splitlines()[-1].endswith("| \\|s−s*\\| within this |")


def test_the_docs_defaults_in_words_are_the_codes():
    """The derived defaults a doc states in numbers (the cell's part pose, the camera's mount) are the code's."""
    from vs_lines.cell.config import PartConfig
    from vs_lines.model.arm import default_mount

    part, camera = SCHEMA["part"], SCHEMA["camera"]
    assert f"the cell's, {value_text(tuple(PartConfig().position.tolist()))}" in part["position"].doc
    assert np.allclose(PartConfig().rotation_vector, [0.0, 0.0, np.pi]) and "[0, 0, π]" in part["rotation_vector"].doc
    assert f"else {value_text(tuple(default_mount()[:3, 3].tolist()))}" in camera["mount_translation"].doc
