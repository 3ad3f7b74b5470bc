"""Reading validated JSON files (scenes, designs, tasks) with errors that name the file."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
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
