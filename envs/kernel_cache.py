"""Keep numba's on-disk kernel cache consistent with the sources it was compiled from.

numba (``cache=True``) checks only the file that defines a cached function: a kernel that calls
a jitted function of another module keeps the callee's old machine code after that module
changes, silently (a stale frame insertion crashed on a bug already fixed in its callee). So
the first import of a project package hashes every source file that uses numba and, when the
hash differs from the one the cache was built with, deletes the project's numba cache files
before any kernel loads; they are rebuilt on first use. With ``NUMBA_CACHE_DIR`` set, numba keeps
the cache there instead of in ``__pycache__``; the guard then clears the project's folders
there and keeps its stamp there too, since each cache location has its own state.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from numba.core import caching, config

PACKAGES = ("envs", "agents", "placement")  # top-level packages with cached kernels
STAMP = "numba_sources.sha256"  # kept in envs/__pycache__ beside numba's own files
CACHE_SUFFIXES = (".nbi", ".nbc")

_checked = False


def kernel_sources(root: Path) -> list[Path]:
    """The project's Python files under ``root`` that use numba, in a fixed order."""
    files = []
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            if "numba" in path.read_text(encoding="utf-8"):
                files.append(path)
    return files


def files_digest(root: Path, files: list[Path]) -> str:
    """SHA-256 over the paths (relative to ``root``) and contents of ``files``, in order."""
    digest = hashlib.sha256()
    for path in files:
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


def sources_digest(root: Path) -> str:
    """:func:`files_digest` of :func:`kernel_sources`."""
    return files_digest(root, kernel_sources(root))


def cache_dirs(root: Path) -> list[Path]:
    """Existing folders where numba keeps the cache of the project's kernels: each source
    folder's ``__pycache__``, or with ``NUMBA_CACHE_DIR`` the folder numba derives there from
    each source folder (:class:`numba.core.caching.UserProvidedCacheLocator`)."""
    folders = {path.parent for package in PACKAGES for path in (root / package).rglob("*.py")}
    if config.CACHE_DIR:
        subpath = caching.UserProvidedCacheLocator.get_suitable_cache_subpath
        found = [Path(config.CACHE_DIR) / subpath(str(folder / "x.py")) for folder in folders]
    else:
        found = [folder / "__pycache__" for folder in folders]
    return sorted(folder for folder in found if folder.is_dir())


def refresh_kernel_cache(root: Path | None = None) -> bool:
    """Delete the project's numba cache files if the kernel sources changed since they were
    built; returns whether it did. Runs once per process; a read-only tree is left alone
    (numba then caches elsewhere or not at all)."""
    global _checked
    if _checked and root is None:
        return False
    _checked = True
    root = Path(__file__).resolve().parent.parent if root is None else root
    user_dir = config.CACHE_DIR
    stamp = (
        Path(user_dir) / f"{STAMP}.{hashlib.sha1(str(root).encode()).hexdigest()[:12]}"
        if user_dir
        else root / "envs" / "__pycache__" / STAMP
    )
    digest = sources_digest(root)
    try:
        if stamp.read_text(encoding="utf-8").strip() == digest:
            return False
    except OSError:
        pass  # no stamp yet: a fresh tree, or one cached before this check existed
    try:
        for cache_dir in cache_dirs(root):
            for path in cache_dir.iterdir():
                if path.suffix in CACHE_SUFFIXES:
                    path.unlink(missing_ok=True)
        stamp.parent.mkdir(parents=True, exist_ok=True)
        temporary = stamp.with_name(f"{STAMP}.{os.getpid()}.tmp")
        temporary.write_text(digest + "\n", encoding="utf-8")
        temporary.replace(stamp)
    except OSError:
        return False
    return True
