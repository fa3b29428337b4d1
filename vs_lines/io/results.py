"""A sweep's results file: JSON lines, appended, held by one sweep at a time.

The file itself is locked (a POSIX ``fcntl`` lock, held by the sweep's process only, not by its workers, and
released when that process ends, however it ends), so a second sweep on it stops at once instead of running
every case again, and no lock file is left behind. The lock is the process's: the file is read and written
through its one descriptor (closing any other descriptor of the file in the process would release it). Its records
are read back for resuming; a line cut short by a kill is dropped (cut off the file before appending), any
other line that is not a JSON object means the file is not a results file, and it is left as it is.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
from pathlib import Path
from types import TracebackType
from typing import Any

from vs_lines.errors import OutputPathError
from vs_lines.io.strict_json import dumps
from vs_lines.io.targets import check_output
from vs_lines.io.write import failure, write_all

Record = dict[str, Any]


class ResultsFile:
    """The locked results file at ``path`` (``option`` names it in messages): use as a context manager."""

    def __init__(self, path: Path, option: str = "--results") -> None:
        self.path, self.option = Path(path), option
        self._descriptor = -1
        self._created = False
        self._written = False

    def __enter__(self) -> ResultsFile:
        check_output(self.path, self.option, regular=True)
        self._created = not self.path.exists()
        try:
            self._descriptor = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_APPEND | os.O_CLOEXEC, 0o666)
        except OSError as exc:
            raise failure(self.path, exc) from None
        try:
            fcntl.lockf(self._descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            self._close()
            if exc.errno in (errno.EACCES, errno.EAGAIN):
                raise OutputPathError(f"{self.option} {self.path}: another sweep is writing it; wait for it to "
                                      f"end, or give another {self.option}") from None
            raise failure(self.path, exc) from None
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        if self._created and not self._written and os.fstat(self._descriptor).st_size == 0:
            self.path.unlink(missing_ok=True)  # a sweep that wrote nothing leaves nothing
        self._close()

    def records(self) -> list[Record]:
        """Every complete record, after cutting off a last line left unfinished by a kill (one that starts as a
        record, ``{``, and does not parse).

        Raises:
            OutputPathError: any other line that is not a JSON object: not a results file; it is left as it is.
        """
        text = self._read()
        lines = text.split(b"\n")
        last = lines.pop()  # b"" after a final newline
        if last and _record(last) is None and last.lstrip().startswith(b"{"):
            self._truncate(len(text) - len(last))
        else:
            lines.append(last)
        return parse_records([line.decode("utf-8", "replace") for line in lines], f"{self.option} {self.path}")

    def clear(self) -> None:
        """Empty the file: a run that writes its records afresh rather than resuming."""
        self._truncate(0)

    def append(self, records: list[Record]) -> None:
        """Append ``records`` (one strict-JSON line each, ending a last line cut short) and flush them to disk.

        Raises:
            OutputError: the write failed (exit 74).
        """
        try:
            ends_open = self._size() > 0 and os.pread(self._descriptor, 1, self._size() - 1) != b"\n"
            write_all(self._descriptor, (b"\n" if ends_open else b"") +
                      "".join(dumps(r) + "\n" for r in records).encode("utf-8"))
            os.fsync(self._descriptor)
        except OSError as exc:
            raise failure(self.path, exc) from None
        self._written = self._written or bool(records)

    def _read(self) -> bytes:
        size, chunks, offset = self._size(), [], 0
        while offset < size:
            chunk = os.pread(self._descriptor, min(1 << 20, size - offset), offset)
            if not chunk:
                break
            chunks.append(chunk)
            offset += len(chunk)
        return b"".join(chunks)

    def _size(self) -> int:
        return os.fstat(self._descriptor).st_size

    def _truncate(self, size: int) -> None:
        try:
            os.ftruncate(self._descriptor, size)
        except OSError as exc:
            raise failure(self.path, exc) from None

    def _close(self) -> None:
        if self._descriptor >= 0:
            os.close(self._descriptor)
            self._descriptor = -1


def _record(line: bytes) -> Record | None:
    """The JSON object on ``line``, or None."""
    try:
        value = json.loads(line)
    except (ValueError, RecursionError):
        return None
    return value if isinstance(value, dict) else None


def parse_records(lines: list[str], source: str) -> list[Record]:
    """The records on ``lines`` (blank ones skipped); ``source`` names the file in messages.

    Raises:
        OutputPathError: a line that is not a JSON object, naming it.
    """
    records = []
    for number, line in enumerate(lines, start=1):
        record = _record(line.encode("utf-8"))
        if record is None and line.strip():
            raise OutputPathError(f"{source}: line {number} is not a JSON record of `vs-lines sweep`; give a "
                                  "results file of a sweep")
        records += [record] if record is not None else []
    return records

