"""vs-lines: visual servoing from lines (Andreff, Espiau & Horaud) in a simulated welding cell.

Rooms, dependency direction down only (see docs/architecture.md):
``geometry`` (numpy) -> ``control`` -> ``model`` -> ``kinematic``, ``cell``, ``robot``, ``vision`` -> ``plants``
-> ``loop`` -> ``studies`` -> ``cli`` (``config``, ``record`` and ``io`` beside them).
"""

from vs_lines.errors import VsLinesError

__all__ = ["VsLinesError"]
__version__ = "0.1.0"
