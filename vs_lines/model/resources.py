"""Where the data shipped with vs-lines lives: the top-level ``scenes/`` and ``models/`` folders of a checkout,
installed as ``vs_lines/scenes`` and ``vs_lines/models`` by ``pip install`` (see pyproject.toml)."""

from __future__ import annotations

from pathlib import Path

from vs_lines.errors import VsLinesError

_PACKAGE = Path(__file__).resolve().parents[1]  # vs_lines/ (this module is vs_lines/model/resources.py)


def data_dir(name: str) -> Path:
    """The folder of shipped data ``name`` ("scenes" or "models"), in a checkout or an installed wheel."""
    for candidate in (_PACKAGE.parent / name, _PACKAGE / name):
        if candidate.is_dir() and any(candidate.iterdir()):
            return candidate
    raise VsLinesError(f"the shipped data folder {name!r} is missing from this installation: reinstall vs-lines "
                       "with `pip install .` from a checkout")
