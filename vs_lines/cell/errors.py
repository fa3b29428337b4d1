"""Errors of the welding cell: invalid configuration and an unusable OpenGL backend."""

from vs_lines.errors import VsLinesError


class CellError(VsLinesError, ValueError):
    """A cell configuration value is invalid; the message names the key, the value and the valid range."""


class RenderBackendError(VsLinesError, RuntimeError):
    """No OpenGL context could be created for offscreen rendering; the message says which variable to set."""
