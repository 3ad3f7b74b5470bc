"""Provenance of stored experiment results: :mod:`envs.provenance`, under the experiments' name."""

from envs.provenance import (
    PLACEMENT_CODE,
    ROOT,
    SCHEDULING_CODE,
    code_files,
    code_version,
    json_values,
)

__all__ = ["PLACEMENT_CODE", "ROOT", "SCHEDULING_CODE", "code_files", "code_version", "json_values"]
