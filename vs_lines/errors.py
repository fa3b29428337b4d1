"""The package's exception types: one root, so callers can catch everything vs-lines raises on purpose."""


class VsLinesError(Exception):
    """Root of every error vs-lines raises on purpose (bad input, impossible geometry)."""

    #: The configuration field the error is about ("" if none), set by :func:`vs_lines.validation.invalid`, so
    #: that a caller that knows where the value came from (a scenario file) can name its own key.
    field: str = ""


class GeometryError(VsLinesError, ValueError):
    """A geometric value violates its constraints (non-unit vector, line through the optical centre, ...)."""


class ScenarioError(VsLinesError, ValueError):
    """A scenario file or option is invalid; the message names the file, the key, the value and the fix."""


class RobotError(VsLinesError, ValueError):
    """The arm's description or a robot command is invalid; the message names the value and valid range.

    Defined here, not in :mod:`vs_lines.robot`, because :mod:`vs_lines.arm` raises it without Pinocchio."""


class CalibrationError(VsLinesError, ValueError):
    """A camera calibration (a file, or the images it is computed from) is unusable; the message names the file
    and the node or value at fault."""
