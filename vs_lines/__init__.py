"""vs-lines: visual servoing from lines (Andreff, Espiau & Horaud) in a simulated welding cell.

Rooms, dependency direction down only (see docs/architecture.md):
``geometry`` (numpy) -> ``control`` -> ``model`` -> ``kinematic``, ``cell``, ``robot``, ``vision`` -> ``plants``
-> ``loop`` -> ``studies`` -> ``cli`` (``config``, ``record`` and ``io`` beside them).
"""

import importlib
from importlib.metadata import PackageNotFoundError, version
from typing import Any

from vs_lines.errors import VsLinesError

#: The flat API (:mod:`vs_lines.api`), loaded on first use (PEP 562): ``import vs_lines`` stays as light as the
#: kinematic command line needs.
_API = ("KINEMATIC", "MUJOCO", "Result", "Scenario", "Status", "load", "run", "sweep", "track", "weld")
__all__ = ["KINEMATIC", "MUJOCO", "Result", "Scenario", "Status", "VsLinesError", "load", "run", "sweep", "track",
           "weld"]
try:  # the one declaration is pyproject.toml's, as the installed package's metadata carries it
    __version__ = version("vs-lines")
except PackageNotFoundError:  # run from a source tree that was never installed
    __version__ = "0+unknown"


def __getattr__(name: str) -> Any:
    if name in _API:
        return getattr(importlib.import_module("vs_lines.api"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
