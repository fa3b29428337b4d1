"""A recording streamed to stdout through vs-lines' own hands.

rerun's stdout sink writes to file descriptor 1 from native code; when the reader goes away (``| head -c 10``)
that writer can block where no Python signal handler runs, so the run hung, deaf to Ctrl-C. The relay puts a
pipe of its own on descriptor 1 for rerun to write into and copies it to the real stdout from a thread: a reader
that goes away is only remembered (the rest is read and dropped), so rerun never meets a closed pipe, and the
run ends as usual, then exits 141 (:func:`vs_lines.record.recorder.close_recording`).
"""

from __future__ import annotations

import os
import sys
import threading

from vs_lines.io.write import write_all

CHUNK_BYTES = 1 << 16  #: what one read of the relay's pipe takes at most


class StdoutRelay:
    """Descriptor 1 redirected into a pipe that a thread copies to the real stdout, until :meth:`close`."""

    def __init__(self) -> None:
        sys.stdout.flush()
        self._stdout = os.dup(1)
        self._source, sink = os.pipe()
        os.dup2(sink, 1)
        os.close(sink)
        self.reader_gone = False  #: the real stdout's reader went away
        self.error: OSError | None = None  #: the real stdout could not be written (a full disk)
        self._thread = threading.Thread(target=self._copy, name="vs-lines stdout relay", daemon=True)
        self._thread.start()

    def _copy(self) -> None:
        while data := os.read(self._source, CHUNK_BYTES):
            if self.reader_gone or self.error is not None:
                continue  # drained, so that the writer never blocks
            try:
                write_all(self._stdout, data)
            except (BrokenPipeError, ConnectionResetError):
                self.reader_gone = True
            except OSError as error:
                self.error = error

    def close(self) -> None:
        """Give descriptor 1 back (the pipe's last writer closes with it), copy what is left, stop the thread."""
        sys.stdout.flush()
        os.dup2(self._stdout, 1)
        self._thread.join()
        os.close(self._source)
        os.close(self._stdout)
