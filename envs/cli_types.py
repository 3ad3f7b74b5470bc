"""Argument types for the experiments' command lines.

Bad values must fail at parse time with an argparse error naming the option, not as a
traceback from deep inside an episode (or, for zero seeds, from an empty summary table).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

T = TypeVar("T", int, float)


def _checked(
    convert: Callable[[str], T], accept: Callable[[T], bool], allowed: str, name: str
) -> Callable[[str], T]:
    """An argparse type: ``convert`` the text, then require ``accept``; errors say ``allowed``."""

    def parse(text: str) -> T:
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {text!r}") from None
        if not accept(value):
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {value}")
        return value

    parse.__name__ = name
    return parse


positive_int = _checked(int, lambda v: v >= 1, "an integer >= 1", "positive_int")
"""An integer >= 1 (seeds, steps, cameras)."""
non_negative_int = _checked(int, lambda v: v >= 0, "an integer >= 0", "non_negative_int")
"""An integer >= 0 (a seed)."""
positive_float = _checked(
    float, lambda v: math.isfinite(v) and v > 0, "a finite number > 0", "positive_float"
)
"""A finite number > 0 (durations, s)."""
unit_fraction = _checked(float, lambda v: 0 < v <= 1, "a number in (0, 1]", "unit_fraction")
"""A number in (0, 1] (the camera resolution factor)."""


def existing_file(text: str) -> Path:
    """A path to an existing file (a config, a design)."""
    if not Path(text).is_file():
        raise argparse.ArgumentTypeError(f"must be an existing file, got {text!r}")
    return Path(text)
