"""Where an output may go, checked before anything runs.

A path names one of:

- nothing yet, or a regular file (possibly through a symbolic link): written atomically, the link kept and its
  target replaced;
- a character device (``/dev/null``, a terminal, ``/dev/stdout``) or a FIFO: written in place, as asked;
- anything else (a folder, a block device, a socket, a dangling link): refused with exit 2.

An output that is one of the run's inputs, or two outputs on one path, is refused too: writing would destroy the
input, or one output the other.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Mapping
from enum import Enum
from pathlib import Path

from vs_lines.errors import OutputPathError


class Kind(Enum):
    """What an output path names."""

    NEW = "new"  #: nothing yet: created atomically
    REGULAR = "regular"  #: a regular file (or a link to one): replaced atomically
    STREAM = "stream"  #: a character device or a FIFO: written in place
    REFUSED = "refused"  #: a folder, a block device, a socket, a dangling link


def kind_of(path: Path) -> tuple[Kind, str]:
    """What ``path`` names, and in words (for messages)."""
    try:
        mode = os.stat(path).st_mode  # follows links: the link's target decides
    except FileNotFoundError:
        return (Kind.REFUSED, "a symbolic link to nothing") if os.path.lexists(path) else (Kind.NEW, "new")
    except OSError as exc:
        return Kind.REFUSED, f"unreadable ({exc.strerror})"
    if stat.S_ISREG(mode):
        return Kind.REGULAR, "a regular file"
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return Kind.STREAM, "a FIFO" if stat.S_ISFIFO(mode) else "a character device"
    return Kind.REFUSED, {stat.S_IFDIR: "a folder", stat.S_IFBLK: "a block device",
                          stat.S_IFSOCK: "a socket"}.get(stat.S_IFMT(mode), "not a file")


def check_output(path: Path | None, option: str, *, regular: bool = False) -> None:
    """Refuse ``path`` for ``option`` unless it can be written as :mod:`vs_lines.io.targets` says; with
    ``regular``, only a regular file or a new path (a results file is read back and locked).

    Raises:
        OutputPathError: naming the option, the path and why.
    """
    if path is None:
        return
    kind, what = kind_of(path)
    if kind is Kind.REFUSED or (regular and kind is Kind.STREAM):
        need = "a regular file or a new path" if regular else "a file, a new path, a character device or a FIFO"
        raise OutputPathError(f"{option} {path}: is {what}; give {need}")
    if kind is Kind.STREAM:
        return
    folder = Path(os.path.realpath(path)).parent
    if not folder.is_dir():
        raise OutputPathError(f"{option} {path}: its folder {folder} does not exist; create it first")
    if not os.access(folder, os.W_OK | os.X_OK) or (kind is Kind.REGULAR and not os.access(path, os.W_OK)):
        raise OutputPathError(f"{option} {path}: cannot write there (read-only file or folder)")


def check_folder(path: Path | None, option: str) -> None:
    """Refuse an output folder that exists and is not a folder, or whose parent is missing or read-only."""
    if path is None:
        return
    if path.exists() and not path.is_dir():
        raise OutputPathError(f"{option} {path}: exists and is not a folder")
    existing = next(p for p in (path, *path.absolute().parents) if p.exists())
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputPathError(f"{option} {path}: cannot write there ({existing} is read-only)")


def check_distinct(outputs: Mapping[str, Path | None], inputs: Mapping[str, Path | None]) -> None:
    """Refuse an output on the same file as an input or as another output (links and ``..`` resolved).

    Args:
        outputs: option → path (None: not written).
        inputs: what the run reads, in words (``the scenario``, ``[camera] calibration``) → path.

    Raises:
        OutputPathError: naming both.
    """
    seen: dict[str, str] = {}
    for label, path in inputs.items():
        if path is not None:
            seen.setdefault(_identity(path), f"{label} {path}, an input of the run")
    for option, path in outputs.items():
        if path is None or kind_of(path)[0] is Kind.STREAM:  # /dev/null twice is fine
            continue
        key = _identity(path)
        if key in seen:
            raise OutputPathError(f"{option} {path}: is the same file as {seen[key]}; write it elsewhere")
        seen[key] = f"{option} {path}"


def _identity(path: Path) -> str:
    """One key per file: device and inode when it exists, else its resolved absolute path."""
    try:
        info = os.stat(path)
        return f"inode {info.st_dev}:{info.st_ino}"
    except OSError:
        return f"path {os.path.realpath(path)}"
