"""vs-lines: visual servoing from lines (Andreff, Espiau & Horaud) in a simulated welding cell.

Rooms, dependency direction down only (see docs/architecture.md):
``geometry`` (numpy) -> ``control`` -> ``model`` -> ``kinematic``, ``cell``, ``robot``, ``vision`` -> ``plants``
-> ``loop`` -> ``studies`` -> ``cli`` (``config``, ``record`` and ``io`` beside them).
"""

from importlib.metadata import PackageNotFoundError, version

from vs_lines.errors import VsLinesError

__all__ = ["VsLinesError"]
try:  # the one declaration is pyproject.toml's, as the installed package's metadata carries it
    __version__ = version("vs-lines")
except PackageNotFoundError:  # run from a source tree that was never installed
    __version__ = "0+unknown"
