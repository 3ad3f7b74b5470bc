"""Strict field readers for user files: each error names the field's path and what is allowed.

Paths look like ``limbs[2].contact_point``; values come from parsed JSON or YAML.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from envs.json_files import is_number


def string(value: Any, where: str) -> str:
    if not isinstance(value, str) or not value:
        raise ValueError(f"{where} must be a non-empty string, got {value!r}")
    return value


def strings(value: Any, where: str) -> tuple[str, ...]:
    if not isinstance(value, list):
        raise ValueError(f"{where} must be a list of non-empty strings, got {value!r}")
    return tuple(string(v, f"{where}[{i}]") for i, v in enumerate(value))


def number(value: Any, where: str, low: float | None = None, strict: bool = False) -> float:
    """A finite number, at least ``low`` (above it if ``strict``)."""
    if not is_number(value):
        raise ValueError(f"{where} must be a finite number, got {value!r}")
    if low is not None and (value <= low if strict else value < low):
        raise ValueError(f"{where} must be {'>' if strict else '>='} {low}, got {value!r}")
    return float(value)


def optional_positive(value: Any, where: str) -> float | None:
    """``None`` or a finite number > 0."""
    return None if value is None else number(value, where, 0.0, strict=True)


def vector(value: Any, n: int, where: str) -> tuple[float, ...]:
    ok = isinstance(value, list) and len(value) == n and all(is_number(v) for v in value)
    if not ok:
        raise ValueError(f"{where} must be a list of {n} finite numbers, got {value!r}")
    return tuple(float(v) for v in value)


def choice(value: Any, allowed: Iterable[str], where: str) -> str:
    allowed = tuple(allowed)
    if value not in allowed:
        raise ValueError(f"{where} must be one of {list(allowed)}, got {value!r}")
    return value
