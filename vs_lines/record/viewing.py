"""Where a recording goes: a file (the default), or live to a rerun viewer. Rerun-free, so that the command line
can offer the options without importing rerun (a kinematic run that records nothing never imports it).

The options mirror rerun's own ``rr.script_add_args`` (``--headless``, ``--connect``, ``--url``, ``--serve``,
``--save``, ``--stdout``; identical in rerun-sdk 0.38 and 0.46), with two differences that keep a headless run
unchanged: without an option the recording goes to a file, not to a spawned viewer (``--spawn`` asks for one),
and ``--save`` is ``--record``. ``tests/test_viewing.py`` checks the names against rerun's.
"""

from __future__ import annotations

import argparse
import socket
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, cast
from urllib.parse import urlsplit

from vs_lines.errors import VsLinesError
from vs_lines.validation import Spec, check_fields

Mode = Literal["file", "spawn", "connect", "serve", "stdout"]
DEFAULT_URL = "rerun+http://127.0.0.1:9876/proxy"  #: where ``--connect`` finds a viewer (rerun's default)
LIVE_OPTIONS = ("spawn", "connect", "serve", "stdout")  #: the options that replace the file
MODE = Spec("choice", choices=("file", *LIVE_OPTIONS))  #: where a recording goes


@dataclass(frozen=True)
class Viewing:
    """One destination of a recording.

    ``file``: save to ``path`` (.rrd). ``spawn``: start a native viewer and stream to it. ``connect``: stream to
    the viewer (or ``rerun --serve-grpc`` proxy) at ``url``. ``serve``: host a gRPC server on ``grpc_port`` and a
    web viewer on ``web_port`` (rerun's defaults 9876 and 9090 when None), kept up after the run until Ctrl-C.
    ``stdout``: write the stream to stdout, for ``| rerun -``.
    """

    mode: Mode = "file"
    path: Path | None = None
    url: str | None = None
    grpc_port: int | None = None
    web_port: int | None = None
    open_browser: bool = True

    def __post_init__(self) -> None:
        check_fields(self, {"mode": MODE}, VsLinesError)
        if self.mode == "file" and (self.path is None or Path(self.path).suffix != ".rrd"):
            raise VsLinesError(f"--record {self.path}: a rerun recording file must end in .rrd")

    def check_reachable(self, timeout_s: float = 2.0) -> None:
        """For ``connect``: fail now, before the run, if nothing listens at the URL.

        Raises:
            VsLinesError: a malformed URL, or no viewer listening there.
        """
        if self.mode != "connect":
            return
        url = self.url or DEFAULT_URL
        parsed = urlsplit(url)
        if parsed.scheme not in ("rerun", "rerun+http", "rerun+https") or not parsed.hostname:
            raise VsLinesError(f"--url {url}: expected rerun+http://HOST:PORT/proxy")
        try:
            socket.create_connection((parsed.hostname, parsed.port or 9876), timeout=timeout_s).close()
        except OSError as error:
            raise VsLinesError(f"--connect {url}: no rerun viewer listens there ({error.strerror or error}); "
                               "start one with `rerun`, or pass its address with --url") from None

    def describe(self) -> str:
        """Where the recording went, for the line that lists a run's outputs."""
        return {
            "file": f"wrote {self.path} (recording)",
            "spawn": "sent the recording to a spawned rerun viewer",
            "connect": f"sent the recording to the viewer at {self.url or DEFAULT_URL}",
            "serve": "served the recording over gRPC and to a web viewer",
            "stdout": "wrote the recording to stdout",
        }[self.mode]


def add_viewing_args(parser: argparse.ArgumentParser, default_record: str) -> None:
    """Add the recording and live-viewing options to ``parser`` (``default_record`` explains ``--record``'s
    default in the help)."""
    group = parser.add_argument_group("recording and live viewing (rerun's standard options)")
    where = group.add_mutually_exclusive_group()
    where.add_argument("--record", "--save", dest="record", type=Path, default=None, metavar="PATH.rrd",
                       help=f"write the rerun recording to this file ({default_record})")
    where.add_argument("--no-record", action="store_true", help="write no recording (the summary is still written)")
    where.add_argument("--spawn", action="store_true", help="spawn a rerun viewer and watch the run live")
    where.add_argument("--connect", action="store_true",
                       help=f"stream live to a running viewer (at --url, default {DEFAULT_URL})")
    where.add_argument("--serve", action="store_true", help="serve the run over gRPC and to a web viewer in the "
                       "browser (ports 9876 and 9090), kept up after the run until Ctrl-C")
    where.add_argument("--stdout", action="store_true", help="write the recording to stdout, to pipe into "
                       "`rerun -`; the JSON summary then goes to stderr")
    group.add_argument("--url", default=None, help="with --connect: the viewer's gRPC URL")
    group.add_argument("--headless", action="store_true",
                       help="no viewer (the default: the recording goes to a file); accepted as in rerun scripts")


def viewing_from_args(args: argparse.Namespace, default_path: Path | None) -> Viewing | None:
    """The destination the parsed options ask for; ``default_path`` when none is given (None: no recording,
    also with ``--no-record``).

    Raises:
        VsLinesError: ``--url`` without ``--connect``, ``--headless`` with ``--spawn``, or ``--stdout`` onto a
            terminal.
    """
    if args.url is not None and not args.connect:
        raise VsLinesError(f"--url {args.url}: goes with --connect")
    if args.headless and args.spawn:
        raise VsLinesError("--headless and --spawn: choose one")
    if args.stdout and sys.stdout.isatty():
        raise VsLinesError("--stdout: stdout is a terminal; pipe it into a viewer: vs-lines run --stdout | rerun -")
    if getattr(args, "no_record", False):
        return None
    live = next((mode for mode in LIVE_OPTIONS if getattr(args, mode)), None)
    if live is not None:
        return Viewing(cast(Mode, live), url=args.url)
    path = args.record or default_path
    return Viewing("file", path=path) if path is not None else None
