"""Writing an output whole, with every error caught and named.

A regular file (or a new path) is written to a temporary file in its folder, flushed to the disk and renamed
over the target, so that a reader, a crash or a full disk never leaves half a file, and a failed write leaves
the previous file as it was. A link is kept: its target is what is replaced. A character device or a FIFO is
written in place (a FIFO with no reader is an error, not a hang). Anything else is refused
(:mod:`vs_lines.io.targets`).
"""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path
from typing import Any

from vs_lines.errors import OutputError, OutputPathError
from vs_lines.io.strict_json import dumps
from vs_lines.io.targets import Kind, kind_of


def write_json(path: Path, data: Any) -> None:
    """``data`` as strict, indented JSON and a final newline (see :func:`write_bytes`)."""
    write_text(path, dumps(data, indent=2) + "\n")


def write_text(path: Path, text: str) -> None:
    """``text`` in UTF-8 (see :func:`write_bytes`)."""
    write_bytes(path, text.encode("utf-8"))


def write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path``: atomically for a regular file or a new path, in place for a character
    device or a FIFO.

    Raises:
        OutputPathError: a path that is not to be written (a folder, a socket, a dangling link; exit 2).
        OutputError: the write failed (a full disk, an I/O error, a FIFO with no reader; exit 74).
    """
    path = Path(path)
    kind, what = kind_of(path)
    if kind is Kind.REFUSED:
        raise OutputPathError(f"{path}: is {what}; it is not written")
    if kind is Kind.STREAM:
        _write_in_place(path, data)
    else:
        _replace(Path(os.path.realpath(path)) if kind is Kind.REGULAR else path, data, path)


def failure(path: Path, exc: OSError) -> OutputError:
    """The error of a failed write to ``path``, with the system's reason and its code (``ENOSPC``)."""
    code = errno.errorcode.get(exc.errno or 0, "")
    reason = f"{exc.strerror or exc} ({code})" if code else str(exc.strerror or exc)
    return OutputError(f"{path}: could not be written: {reason}")


def write_all(descriptor: int, data: bytes) -> None:
    """Write every byte of ``data`` (``os.write`` may write fewer)."""
    view = memoryview(data)
    while view:
        view = view[os.write(descriptor, view):]


def staged(path: Path) -> tuple[Path, Path]:
    """For a writer that opens its file itself (a rerun recording): the temporary file to write, beside the
    target, and the target to move it onto with :func:`put_in_place` once it is complete; for a device or a
    FIFO, the path itself twice (written in place).

    Raises:
        OutputPathError: a path that is not to be written; OutputError: the folder refuses the file.
    """
    path = Path(path)
    kind, what = kind_of(path)
    if kind is Kind.REFUSED:
        raise OutputPathError(f"{path}: is {what}; it is not written")
    if kind is Kind.STREAM:
        return path, path
    target = Path(os.path.realpath(path)) if kind is Kind.REGULAR else path
    descriptor, temporary = _temporary(target, path)
    os.close(descriptor)
    return temporary, target


def put_in_place(temporary: Path, target: Path) -> None:
    """Move the complete ``temporary`` of :func:`staged` onto ``target`` (nothing for a device or a FIFO)."""
    if temporary == target:
        return
    try:
        os.replace(temporary, target)
    except OSError as exc:
        temporary.unlink(missing_ok=True)
        raise failure(target, exc) from None


def _temporary(target: Path, named: Path) -> tuple[int, Path]:
    """A new empty file beside ``target`` with ``target``'s mode (a new file's from the umask), open."""
    try:
        descriptor, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as exc:
        raise failure(named, exc) from None
    os.fchmod(descriptor, _mode(target))  # mkstemp's 0600 would hide the file from other users
    return descriptor, Path(temporary)


def _replace(target: Path, data: bytes, named: Path) -> None:
    """Atomic replace of ``target`` by ``data``: its mode kept (a new file's from the umask)."""
    descriptor, temporary = _temporary(target, named)
    try:
        write_all(descriptor, data)
        os.fsync(descriptor)
        os.close(descriptor)
        descriptor = -1
        os.replace(temporary, target)
    except OSError as exc:
        raise failure(named, exc) from None
    finally:
        if descriptor >= 0:
            os.close(descriptor)
        if os.path.lexists(temporary):
            os.unlink(temporary)


def _mode(target: Path) -> int:
    """The permission bits to give ``target``: its own when it exists, else 0666 less the umask."""
    try:
        return os.stat(target).st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _write_in_place(path: Path, data: bytes) -> None:
    """Write ``data`` into the device or FIFO at ``path``, never blocking on a FIFO that nobody reads."""
    try:
        descriptor = os.open(path, os.O_WRONLY | os.O_NONBLOCK | os.O_NOCTTY)
    except OSError as exc:
        if exc.errno == errno.ENXIO:
            raise OutputError(f"{path}: could not be written: it is a FIFO that no process reads") from None
        raise failure(path, exc) from None
    try:
        os.set_blocking(descriptor, True)  # a reader is there: wait for it as a pipe does
        write_all(descriptor, data)
    except OSError as exc:
        raise failure(path, exc) from None
    finally:
        os.close(descriptor)
