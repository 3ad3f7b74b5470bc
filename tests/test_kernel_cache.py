"""The numba cache guard: stale kernel caches are deleted when a kernel source changes."""

from __future__ import annotations

from pathlib import Path

from envs.kernel_cache import STAMP, refresh_kernel_cache


def _tree(root: Path) -> tuple[Path, Path, Path]:
    """A fake project: one kernel module, one plain module, one numba cache file each."""
    for package in ("envs", "agents", "placement"):
        (root / package / "__pycache__").mkdir(parents=True)
    kernel = root / "envs" / "kernels.py"
    kernel.write_text("from numba import njit\n")
    plain = root / "agents" / "plain.py"
    plain.write_text("VALUE = 1\n")
    cached = root / "agents" / "__pycache__" / "kernels.f-1.py311.nbi"
    return kernel, plain, cached


def test_cache_files_go_when_a_kernel_source_changes(tmp_path: Path, monkeypatch) -> None:
    from numba.core import config

    monkeypatch.setattr(config, "CACHE_DIR", "")  # numba's default: caches in __pycache__
    kernel, plain, cached = _tree(tmp_path)
    keep = tmp_path / "agents" / "__pycache__" / "plain.cpython-311.pyc"
    keep.write_text("")
    cached.write_text("")
    assert refresh_kernel_cache(tmp_path)  # no stamp yet: the cache may predate the guard
    assert not cached.exists() and keep.exists()
    assert (tmp_path / "envs" / "__pycache__" / STAMP).exists()

    cached.write_text("")
    assert not refresh_kernel_cache(tmp_path)  # same sources: the cache stays
    assert cached.exists()

    plain.write_text("VALUE = 2\n")  # not a numba module
    assert not refresh_kernel_cache(tmp_path)
    assert cached.exists()

    kernel.write_text("from numba import njit\n\nX = 1\n")
    assert refresh_kernel_cache(tmp_path)
    assert not cached.exists()


def test_a_user_cache_dir_is_cleared_too(tmp_path: Path, monkeypatch) -> None:
    """With NUMBA_CACHE_DIR numba caches outside the tree, in a folder per source folder; a
    stale callee's code there must go as well (it did not: only __pycache__ was cleared)."""
    from numba.core import caching, config

    tree = tmp_path / "tree"
    kernel, _, _ = _tree(tree)
    user = tmp_path / "numba_cache"
    monkeypatch.setattr(config, "CACHE_DIR", str(user))
    locator = caching.UserProvidedCacheLocator.get_suitable_cache_subpath
    folder = user / locator(str(kernel))
    folder.mkdir(parents=True)
    cached = folder / "kernels.f-1.py311.nbi"
    cached.write_text("")
    assert refresh_kernel_cache(tree)
    assert not cached.exists()
    assert not (tree / "envs" / "__pycache__" / STAMP).exists()  # the stamp lives with the cache
    cached.write_text("")
    assert not refresh_kernel_cache(tree)  # same sources
    assert cached.exists()
    kernel.write_text("from numba import njit\n\nX = 2\n")
    assert refresh_kernel_cache(tree)
    assert not cached.exists()
