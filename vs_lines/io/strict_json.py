"""Strict JSON (RFC 8259): no ``NaN`` or ``Infinity`` tokens, which Python's ``json`` writes by default and
most other readers refuse. A non-finite number becomes ``null``; the key beside it (a ``message``, a
``status``) says why."""

from __future__ import annotations

import json
import math
import numbers
from typing import Any


def strict(value: Any) -> Any:
    """``value`` with every non-finite number replaced by None, numpy scalars and arrays as plain Python
    values, tuples as lists (recursively; dict keys kept)."""
    if isinstance(value, dict):
        return {key: strict(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict(item) for item in value]
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):  # numpy scalars and arrays
        return strict(value.tolist())
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or isinstance(value, numbers.Integral):
        return value
    number = float(value)
    return number if math.isfinite(number) else None


def dumps(value: Any, indent: int | None = None) -> str:
    """``value`` as strict JSON text (see :func:`strict`)."""
    return json.dumps(strict(value), indent=indent, allow_nan=False)
