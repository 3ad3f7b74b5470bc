"""Which code produced a stored result: a digest of the sources that shape it.

Resumable experiments reuse a stored result only when the same specification *and* the same
code made it; otherwise a working tree with results from an older version would print old
numbers as new ones. :func:`code_version` hashes the files under the folders and the modules it
is given (Python sources and data: URDFs, meshes, scene, design and hyper-parameter files;
caches and Markdown notes excluded); any edit there, even to a comment, retires the stored
results, which are then recomputed.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path
from typing import Any

from envs.kernel_cache import files_digest

ROOT = Path(__file__).resolve().parent.parent
SCHEDULING_CODE = ("envs", "agents", "placement", "experiments/harness.py")
PLACEMENT_CODE = ("envs", "placement")
SKIPPED_PARTS = ("__pycache__",)
SKIPPED_SUFFIXES = (".pyc", ".nbi", ".nbc", ".md")


def code_files(paths: tuple[str, ...], root: Path = ROOT) -> list[Path]:
    """The files :func:`code_version` hashes for ``paths`` (folders or files relative to
    ``root``), in a fixed order."""
    files = []
    for name in paths:
        path = root / name
        if path.is_file():
            files.append(path)
        elif path.is_dir():
            files += [
                p
                for p in sorted(path.rglob("*"))
                if p.is_file()
                and not any(part in SKIPPED_PARTS for part in p.relative_to(root).parts)
                and p.suffix not in SKIPPED_SUFFIXES
            ]
        else:
            raise FileNotFoundError(f"code path {name!r} is not under {root}")
    return files


@cache
def code_version(paths: tuple[str, ...] = SCHEDULING_CODE, root: Path = ROOT) -> str:
    """SHA-256 of :func:`code_files` of ``paths`` (computed once per process)."""
    return files_digest(root, code_files(paths, root))


def json_values(record: Any) -> Any:
    """``record`` through JSON and back (unknown types as strings), so tuples, paths and numbers
    compare as a stored copy of it keeps them."""
    return json.loads(json.dumps(record, sort_keys=True, default=str))
