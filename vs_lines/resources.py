"""Where the data shipped with vs-lines lives: the top-level ``scenes/`` and ``models/`` folders of a checkout,
installed as the packages ``vs_lines.scenes`` and ``vs_lines.models`` by ``pip install``."""

from __future__ import annotations

import importlib.resources
from pathlib import Path

_CHECKOUT = Path(__file__).resolve().parent.parent


def data_dir(name: str) -> Path:
    """The folder of shipped data ``name`` ("scenes" or "models"), in a checkout or an installed wheel."""
    in_checkout = _CHECKOUT / name
    if in_checkout.is_dir() and (_CHECKOUT / "pyproject.toml").is_file():
        return in_checkout
    return Path(str(importlib.resources.files(f"vs_lines.{name}")))
