"""Which code produced a stored result: a digest of the sources that shape the runs.

Resumable experiments reuse a stored run only when it was made by the same specification *and*
the same code; otherwise a working tree with runs from an older version would print old numbers
as new ones. The digest covers every file of the packages that define the robots, scenes,
maps and agents (Python sources and data: URDFs, meshes, scene and design files) and the
harness that runs and scores the episodes; any edit there, even to a comment, retires the
stored runs, which are then recomputed.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from envs.kernel_cache import files_digest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("envs", "agents", "placement")
RUN_MODULES = ("experiments/harness.py",)
SKIPPED_PARTS = ("__pycache__",)
SKIPPED_SUFFIXES = (".pyc", ".nbi", ".nbc", ".md")


def code_files(root: Path = ROOT) -> list[Path]:
    """The files :func:`code_version` hashes, in a fixed order (caches and notes excluded)."""
    files = [
        path
        for package in PACKAGES
        for path in sorted((root / package).rglob("*"))
        if path.is_file()
        and not any(part in SKIPPED_PARTS for part in path.relative_to(root).parts)
        and path.suffix not in SKIPPED_SUFFIXES
    ]
    return files + [root / module for module in RUN_MODULES]


@cache
def code_version(root: Path = ROOT) -> str:
    """SHA-256 of :func:`code_files` (computed once per process)."""
    return files_digest(root, code_files(root))
