"""Running ``vs-lines`` as a user does (a subprocess, with a time limit and optionally a memory cap) and the
checks every fault case makes: the exit status, the message, no traceback, the inputs unchanged, no file left
behind."""

from __future__ import annotations

import hashlib
import json
import os
import resource
import stat
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

#: Quick kinematic runs: teaching in the ideal world and 50 cycles, well under a second of work.
KINEMATIC = ("run", "--sim", "kinematic", "--max-steps", "50")
TIMEOUT_S = 120.0  #: any case that takes longer hangs
BAD = "\n[run]\nmax_steps = -5\n"  #: a scenario's bad value (appended to a copy of a built-in one)


class Done:
    """What a finished command left: its exit status and its two streams."""

    def __init__(self, completed: subprocess.CompletedProcess[str]) -> None:
        self.status, self.stdout, self.stderr = completed.returncode, completed.stdout, completed.stderr

    def summary(self) -> dict:
        """The JSON summary a run prints as its last stdout line."""
        return json.loads(self.stdout.strip().splitlines()[-1])


def vs_lines(*args: str, cwd: Path, timeout: float = TIMEOUT_S, memory_mb: int | None = None,
             env: dict[str, str] | None = None) -> Done:
    """Run ``python -m vs_lines ARGS`` in ``cwd``; fail the test on a hang or a traceback."""
    environment = {**os.environ, "MUJOCO_GL": "egl", **(env or {})}
    completed = subprocess.run([sys.executable, "-m", "vs_lines", *args], cwd=cwd, capture_output=True, text=True,
                               timeout=timeout, env=environment, preexec_fn=_memory_cap(memory_mb))
    assert "Traceback" not in completed.stderr, completed.stderr
    return Done(completed)


def _memory_cap(memory_mb: int | None) -> Callable[[], None] | None:
    """A ``preexec_fn`` capping the child's address space, for the cases that could grow without bound."""
    if memory_mb is None:
        return None

    def cap() -> None:
        limit = memory_mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return cap


def fingerprint(folder: Path) -> dict[str, str]:
    """Every entry under ``folder`` (recursively): a regular file's SHA-256, else its kind."""
    prints = {}
    for path in sorted(folder.rglob("*")):
        mode = path.lstat().st_mode
        if stat.S_ISREG(mode):
            prints[str(path.relative_to(folder))] = hashlib.sha256(path.read_bytes()).hexdigest()
        elif stat.S_ISLNK(mode):
            prints[str(path.relative_to(folder))] = f"link to {os.readlink(path)}"
        else:
            kinds = {stat.S_IFIFO: "fifo", stat.S_IFCHR: "char device", stat.S_IFDIR: "folder"}
            prints[str(path.relative_to(folder))] = kinds.get(stat.S_IFMT(mode), "other")
    return prints


def full_device(path: Path) -> Path:
    """A ``/dev/full`` node (writes fail with ENOSPC) at ``path`` in a temporary folder (root only)."""
    try:
        os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 7))
    except PermissionError:
        pytest.skip("making a device node needs root (mknod)")
    return path


def scenario_file(folder: Path, name: str = "mine.toml", extra: str = "") -> Path:
    """A copy of the built-in ``translation`` scenario in ``folder`` (plus ``extra`` TOML)."""
    from vs_lines.config.scenario import load_scenario

    path = folder / name
    path.write_text(Path(load_scenario("translation").source).read_text(encoding="utf-8") + extra,
                    encoding="utf-8")
    return path
