"""Where a study's figures come from: the commit of the code that made them and the date, for the stamp that
every table and figure written into the docs carries."""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  #: the checkout vs-lines runs from (when it runs from one)


def stamp(root: Path = ROOT) -> str:
    """"commit <short hash>, <UTC date and time>", with "(with uncommitted changes)" when the code differs from
    that commit: the files under ``docs/`` aside, which studies write as they run and which change no figure.
    "commit unknown" outside a git checkout."""
    def git(*args: str) -> str:
        try:
            return subprocess.run(["git", *args], capture_output=True, text=True, cwd=root, timeout=30).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""

    commit = git("rev-parse", "--short", "HEAD")
    dirty = commit and git("status", "--porcelain", "--untracked-files=no", "--", ".", ":!docs")
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    return f"commit {commit or 'unknown'}{' (with uncommitted changes)' if dirty else ''}, {when}"


def between_markers(text: str, begin: str, end: str, block: str, source: str) -> str:
    """``text`` with ``block`` (ending in a newline) between its ``begin`` and ``end`` marker lines, which a
    script writes there and nobody by hand; SystemExit naming ``source`` when the markers are missing."""
    if begin not in text or end not in text:
        raise SystemExit(f"{source}: no {begin} ... {end} block to write into")
    head, rest = text.split(begin, 1)
    return head + begin + "\n" + block + rest[rest.index(end):]
