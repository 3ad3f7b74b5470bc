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


def test_cache_files_go_when_a_kernel_source_changes(tmp_path: Path) -> None:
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
