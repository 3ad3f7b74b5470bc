"""Reading validated JSON files (scenes, designs, tasks, robot descriptions) with errors that
name the file, and the strict-key and number checks their readers share."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")


def read_validated(path: str | os.PathLike[str], parse: Callable[[Any], T]) -> T:
    """``parse`` applied to the JSON in ``path``; any ``ValueError`` is prefixed with the path.

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` for invalid JSON.
    """
    source = Path(path)
    try:
        data = json.loads(source.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{source}: not valid JSON ({exc})") from exc
    try:
        return parse(data)
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from exc


def require_object(entry: Any, where: str) -> Mapping[str, Any]:
    """``entry`` if it is a JSON object, else an error naming ``where``."""
    if not isinstance(entry, Mapping):
        raise ValueError(f"{where} must be an object, got {type(entry).__name__}")
    return entry


def check_keys(
    entry: Mapping[str, Any], allowed: Iterable[str], where: str, required: Iterable[str] = ()
) -> None:
    """Reject keys of ``entry`` outside ``allowed`` and missing ``required`` ones."""
    allowed = tuple(allowed)
    prefix = f"{where}." if where else ""  # "" is the file's top level
    for key in entry:
        if key not in allowed:
            raise ValueError(f"{prefix}{key}: unknown key; allowed keys: {', '.join(allowed)}")
    for key in required:
        if key not in entry:
            raise ValueError(f"{where + ': ' if where else ''}missing field '{key}'")


def is_number(value: Any) -> bool:
    """A finite int or float (JSON booleans are not numbers here)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
