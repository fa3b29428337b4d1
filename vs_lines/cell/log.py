"""MuJoCo's warnings, routed to Python's ``logging`` (logger ``vs_lines.mujoco``) instead of MuJoCo's default,
which appends them to ``MUJOCO_LOG.TXT`` in the working folder: vs-lines writes nothing there it was not asked
to. Unconfigured, ``logging`` still prints a warning on stderr."""

from __future__ import annotations

import logging

import mujoco

LOGGER = logging.getLogger("vs_lines.mujoco")


def route_warnings() -> None:
    """Send MuJoCo's warnings to :data:`LOGGER` (MuJoCo's documented hook, ``mju_user_warning``)."""
    mujoco.set_mju_user_warning(_warn)


def _warn(message: str) -> None:
    LOGGER.warning("MuJoCo: %s", message)
