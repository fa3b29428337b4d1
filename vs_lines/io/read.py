"""The text files the program reads whole (a results file, a calibration file): the file must be there and be
UTF-8, or the caller's error says which and why."""

from __future__ import annotations

from pathlib import Path

from vs_lines.errors import VsLinesError


def read_text(path: Path, error: type[VsLinesError], missing: str, unreadable: str) -> str:
    """The UTF-8 text of the regular file ``path``.

    Raises:
        error: ``"<path>: <missing>"`` when ``path`` is no file; ``"<path>: <unreadable> (<reason>)"`` when it
            cannot be read or is not UTF-8.
    """
    if not path.is_file():
        raise error(f"{path}: {missing}")
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: {unreadable} ({exc})") from None
