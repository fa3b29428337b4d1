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

    Defined here, not in :mod:`vs_lines.robot`, because :mod:`vs_lines.model.arm` raises it without Pinocchio."""


class CalibrationError(VsLinesError, ValueError):
    """A camera calibration (a file, or the images it is computed from) is unusable; the message names the file
    and the node or value at fault."""


class ReplayError(VsLinesError, ValueError):
    """A replay's source (a folder of images, a video, a recording, a bag), its taught image or what it needs to
    read them is unusable; the message names the file and the fix (exit 2)."""


class OutputPathError(VsLinesError, ValueError):
    """An output path the program will not write: a folder, a block device, a socket, one of the run's inputs,
    or the same path as another output (exit 2, before anything runs)."""


class OutputError(VsLinesError, OSError):
    """Writing an output failed (a full disk, an I/O error, a read-only target, a closed pipe): exit 74
    (``EX_IOERR``); the message names the file and the cause."""


class RecordingError(OutputError):
    """A run's recording could not be written after the run ended (exit 74). ``summary`` keeps what the run
    found, so that the caller still writes it: a failed recording never costs the summary."""

    run: object = None  #: the run that ended (a ``CellRun``), set where it is known
    summary: dict[str, object] | None = None  #: its summary, set where it is built
    closed_pipe: bool = False  #: streamed to stdout, whose reader went away (exit 141, quietly)
