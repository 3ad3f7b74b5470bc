"""Argument types for the experiments' command lines: :mod:`envs.cli_types`."""

from envs.cli_types import (
    existing_file,
    non_negative_int,
    positive_float,
    positive_int,
    unit_fraction,
)

__all__ = ["existing_file", "non_negative_int", "positive_float", "positive_int", "unit_fraction"]
